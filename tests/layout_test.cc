// One project layout: every stage output path is named by io/project.h (ProjectLayout,
// stage_names, project_files) and nowhere else. This test reads the sources of the engine,
// the app, the viewer and the benchmarks, and fails on a stage folder joined into a path or a
// stage output's file name spelled out as a literal outside io/project.*.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace semap {
namespace {

namespace fs = std::filesystem;

const char* const kStages =
    "check|depth|labels|odometry|fusion|octree|semantic3d|groundmap|recursive|annotations";

// `dir / "fusion"`, "fusion/mesh.ply", "octree.sot"...
const std::regex& StagePathJoin() {
  static const std::regex r(std::string(R"re(/\s*"()re") + kStages + R"re()")re");
  return r;
}
const std::regex& StagePathLiteral() {
  static const std::regex r(std::string(R"re("()re") + kStages + R"re()/)re");
  return r;
}
const std::regex& StageFileLiteral() {
  static const std::regex r(
      R"re("(manifest\.json|bad_frames\.json|mesh\.ply|octree\.sot|octree\.ot|)re"
      R"re(labelled_mesh\.ply|labelled_voxels\.ply|map\.json)")re");
  return r;
}

bool Offends(const std::string& line) {
  // Includes name modules, and resources/labels is not a project's labels stage.
  if (line.find("#include") != std::string::npos ||
      line.find("ResourceDir()") != std::string::npos) {
    return false;
  }
  const auto code = line.substr(0, line.find("//"));
  return std::regex_search(code, StagePathJoin()) || std::regex_search(code, StagePathLiteral()) ||
         std::regex_search(code, StageFileLiteral());
}

TEST(Layout, TheRulesCatchALiteralStagePath) {
  EXPECT_TRUE(Offends(R"re(const fs::path odometry = project / "odometry" / "poses.txt";)re"));
  EXPECT_TRUE(Offends(R"re(record.outputs = {"check/bad_frames.json"};)re"));
  EXPECT_TRUE(Offends(R"re(octree.Write(out_dir / "octree.sot");)re"));
  EXPECT_FALSE(Offends(R"re(return layout.FusionMesh();  // "fusion" / "mesh.ply")re"));
  EXPECT_FALSE(Offends(R"re(progress.BeginStage("depth", n);)re"));
}

TEST(Layout, NoStageOutputPathOutsideTheProjectLayout) {
  const fs::path root = SEMAP_SOURCE_DIR;
  std::vector<std::string> offences;
  int files = 0;
  for (const char* top : {"engine", "app", "ui", "bench"}) {
    for (const auto& entry : fs::recursive_directory_iterator(root / top)) {
      const fs::path& path = entry.path();
      const std::string name = path.filename().string();
      if (!entry.is_regular_file() || (path.extension() != ".cc" && path.extension() != ".h") ||
          name.ends_with("_test.cc") ||
          (path.parent_path().filename() == "io" && path.stem() == "project")) {
        continue;
      }
      ++files;
      std::ifstream in(path);
      std::string line;
      for (int number = 1; std::getline(in, line); ++number) {
        if (Offends(line)) {
          offences.push_back(fs::relative(path, root).string() + ":" + std::to_string(number) +
                             ": " + line);
        }
      }
    }
  }
  EXPECT_GT(files, 200);
  std::string report;
  for (const std::string& o : offences) report += o + "\n";
  EXPECT_TRUE(offences.empty()) << "stage output paths outside io/project.h:\n" << report;
}

}  // namespace
}  // namespace semap
