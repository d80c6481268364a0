// The semap command line as a user meets it: exit codes, messages that name the file and the
// problem, and a small demo run end to end.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "semap_cli.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

using Result = testing::CommandResult;

using testing::PrintedJson;
using testing::Semap;

TEST(Cli, VersionHelpAndUsageErrors) {
  EXPECT_EQ(Semap("--version").exit_code, 0);
  const Result help = Semap("--help");
  EXPECT_EQ(help.exit_code, 0);
  for (const char* command :
       {"demo",       "run",       "info",          "synth",         "depth",
        "eval-depth", "odometry",  "eval-odometry", "fuse",          "eval-labels",
        "train",      "label",     "crf",           "octree",        "groundmap",
        "label-mesh", "export-gt", "propagate",     "simplify-mesh", "train-recursive",
        "recursive",  "view",      "render",        "annotate",      "export-labels"}) {
    EXPECT_NE(help.output.find(command), std::string::npos) << command;
    EXPECT_EQ(Semap(std::string(command) + " --help").exit_code, 0) << command;
  }
  EXPECT_EQ(Semap("no-such-command").exit_code, 2);
  const Result unknown = Semap("no-such-command --help");  // issue 21: was the help, and 0
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.output.find("unknown command 'no-such-command'"), std::string::npos);
  EXPECT_EQ(Semap("info").exit_code, 2);  // DATASET is required
}

TEST(Cli, BadInputGivesMessageAndExitCodeOne) {
  testing::ScratchDir dir;
  const Result missing = Semap((dir / "none").string());
  EXPECT_EQ(missing.exit_code, 2);
  const Result no_dataset = Semap("info " + (dir / "none").string());
  EXPECT_EQ(no_dataset.exit_code, 1);
  EXPECT_NE(no_dataset.output.find("no such file or folder"), std::string::npos);
  testing::WriteFile(dir / "seq/calib.txt",
                     "P0: 1 0 0 0 0 1 0 0 0 0 1 0\nP1: 1 0 0 0 0 1 0 0 0 0 1\n");
  const Result calib = Semap("info " + (dir / "seq").string());
  EXPECT_EQ(calib.exit_code, 1);
  EXPECT_NE(calib.output.find("calib.txt: line 2 (P1): expected 12 numbers"), std::string::npos)
      << calib.output;
  EXPECT_EQ(calib.output.find("internal error"), std::string::npos);
}

TEST(Cli, InfoOnRealKittiFrames) {
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/calib.txt");
  const Result r = Semap("info " + (testing::SharedDataDir() / "kitti-mini").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("frames      6"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1241x376 grayscale"), std::string::npos);
  EXPECT_NE(r.output.find("frame 0 only"), std::string::npos);
  EXPECT_NE(r.output.find("baseline    0.5372 m"), std::string::npos);
}

TEST(Cli, SmallDemoRunsEveryStageAndResumes) {
  testing::ScratchDir dir;
  const std::string out = (dir / "demo").string();
  const Result first = Semap("demo --frames 12 --out " + out);
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("odometry"), std::string::npos);
  const auto manifest = nlohmann::json::parse(testing::ReadFile(dir / "demo/manifest.json"));
  for (const char* stage : {"check", "depth", "odometry", "fusion"}) {
    EXPECT_TRUE(manifest["stages"].contains(stage)) << stage;
  }
  EXPECT_EQ(manifest["dataset"]["frames"], 12);
  EXPECT_TRUE(fs::exists(dir / "demo/dataset/world/world_mesh.ply"));
  // The recursive labeller learns from the training street's SGBM depth, and the recipe says so.
  EXPECT_TRUE(fs::exists(dir / "demo/training/depth/000000.pfm"));
  const auto recipe = nlohmann::json::parse(testing::ReadFile(dir / "demo/training/recipe.json"));
  EXPECT_NE(recipe["commands"].dump().find("train-recursive dataset --depth depth"),
            std::string::npos);
  // The map area: a street and the drive back, each run as two segments, merged per drive and
  // into one area, which sees the ground of both. (This 12-frame street is too short for its
  // drives to see the same ground; area_test checks that what both see is mapped once.)
  EXPECT_NE(first.output.find("segments 0:6 6:12 (context 4)"), std::string::npos) << first.output;
  const auto figure = [&](const char* project, const char* stage, const char* key) {
    const auto m =
        nlohmann::json::parse(testing::ReadFile(dir / "demo/area" / project / "manifest.json"));
    return m["stages"][stage]["summary"][key].get<double>();
  };
  for (const char* drive : {"forward/project", "back/project"}) {
    EXPECT_GT(figure("project", "groundmap", "observed_cells"),
              1.3 * figure(drive, "groundmap", "observed_cells"))
        << drive;
  }
  EXPECT_LE(figure("project", "fusion", "faces"), figure("forward/project", "fusion", "faces") +
                                                      figure("back/project", "fusion", "faces"));
  EXPECT_GT(figure("project", "fusion", "accuracy_pct"), 90);
  EXPECT_NE(testing::ReadFile(dir / "demo/area/workflow/config.yaml").find("--octree-max-depth 12"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "demo/area/workflow/areas/street.json"));
  // Under an X server the demo ends with its report: a section per stage, every picture there.
  if (std::getenv("DISPLAY") != nullptr) {
    const std::string html = testing::ReadFile(dir / "demo/report/index.html");
    for (const char* section : {"run", "odometry", "depth", "labels", "recursive", "fusion",
                                "octree", "semantic3d", "export", "groundmap"}) {
      EXPECT_NE(html.find(std::string("<section id=\"") + section + "\""), std::string::npos)
          << section;
    }
    const std::regex img(R"re(<img src="([^"]+)")re");
    int pictures = 0;
    for (auto it = std::sregex_iterator(html.begin(), html.end(), img);
         it != std::sregex_iterator(); ++it, ++pictures) {
      EXPECT_TRUE(fs::exists(dir / "demo/report" / (*it)[1].str())) << (*it)[1];
    }
    EXPECT_EQ(pictures, 25);  // 15 charts, 3 of its own pictures, 3 label strips, 4 views
  }
  // A second run reuses the world, the models and every stage.
  const Result second = Semap("demo --no-report --frames 12 --out " + out);
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_NE(second.output.find("reusing synthetic world"), std::string::npos);
  EXPECT_NE(second.output.find("reusing the models trained on"), std::string::npos);
  EXPECT_NE(second.output.find("(cached)"), std::string::npos);
  EXPECT_TRUE(std::regex_search(second.output, std::regex(R"(\n  area +[0-9.]+ s \(cached\))")));
  EXPECT_EQ(std::regex_search(second.output, std::regex(R"(\n  (forward|back|area) +[0-9.]+ s  )")),
            false)  // every drive's and the area's runs were cached
      << second.output;
  EXPECT_TRUE(fs::exists(dir / "demo/fusion/mesh.ply"));
  // The export stage renders the labelled mesh into the frames; a hand-labelled mesh takes its
  // place and re-runs it alone: here one box made every face road (0), so every frame's export
  // is road where the mesh is seen and void elsewhere.
  const cv::Mat predicted = cv::imread(out + "/export/labels/000005.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(predicted.empty());
  EXPECT_GT(cv::countNonZero((predicted != 0) & (predicted != 255)), 0);
  testing::WriteFile(dir / "mesh_ops.json", R"({"format": "semap-annotation-script", "version": 1,
    "mesh": [{"op": "box-faces", "min": [-1e4, -1e4, -1e4], "max": [1e4, 1e4, 1e4], "label": 0}]})");
  const Result annotated =
      Semap("annotate " + out + " --script " + (dir / "mesh_ops.json").string());
  ASSERT_EQ(annotated.exit_code, 0) << annotated.output;
  const Result third = Semap("demo --no-report --frames 12 --out " + out);
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(third.output.find("mesh annotations/mesh_labels.ply"), std::string::npos);
  const cv::Mat road = cv::imread(out + "/export/labels/000005.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(road.size(), predicted.size());
  EXPECT_EQ(cv::countNonZero((road != 0) & (road != 255)), 0);
  EXPECT_EQ(cv::countNonZero(road == 255), cv::countNonZero(predicted == 255));
}

// depth writes the maps of exactly the frames asked for, tests them across views with
// --multiview, and names a bad range or poses file.
TEST(Cli, DepthWritesTheFramesAskedForAndTestsThemAcrossViews) {
  testing::ScratchDir dir;
  const std::string world = (dir / "world").string();
  ASSERT_EQ(Semap("synth --frames 6 --width 320 --height 97 --out " + world).exit_code, 0);
  const Result plain = Semap("depth " + world + " --frames 1:5 --out " + (dir / "plain").string());
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  const Result many =
      Semap("depth " + world + " --frames 1:5 --multiview 1 --out " + (dir / "many").string());
  ASSERT_EQ(many.exit_code, 0) << many.output;
  for (int i = 0; i < 6; ++i) {
    for (const char* suffix : {".pfm", ".sigma.pfm"}) {
      const fs::path file = dir / "many" / ("00000" + std::to_string(i) + suffix);
      EXPECT_EQ(fs::exists(file), i >= 1 && i < 5) << file;
    }
  }
  const nlohmann::json one = PrintedJson(plain), two = PrintedJson(many);
  EXPECT_EQ(two["frames"], 4);
  EXPECT_EQ(one["consistency_dropped_pct"], 0.0);
  // Measured on this street (4 frames of 320x97): median relative error 3.70 % alone, 3.20 %
  // with one neighbour on either side; 1.0 % of the tested depths dropped.
  EXPECT_LT(two["accuracy"]["median_rel_error_pct"].get<double>(),
            one["accuracy"]["median_rel_error_pct"].get<double>() - 0.3);
  EXPECT_GT(two["consistency_dropped_pct"].get<double>(), 0.0);
  for (const auto& [frames, message] : std::vector<std::pair<std::string, std::string>>{
           {"5:2", "frame range 5:2 is empty"},
           {"0:9", "frame range 0:9 is outside the dataset's 0:6"},
           {"1:4x", "--frames '1:4x': expected A:B, A: or N"},
           {"-1:3", "--frames '-1:3': expected A:B, A: or N"}}) {
    const Result bad =
        Semap("depth " + world + " --frames " + frames + " --out " + (dir / "bad").string());
    EXPECT_EQ(bad.exit_code, 1) << frames;
    EXPECT_NE(bad.output.find(message), std::string::npos) << bad.output;
  }
  const Result no_poses = Semap("depth " + world + " --multiview 1 --poses " +
                                (dir / "none.txt").string() + " --out " + (dir / "bad").string());
  EXPECT_EQ(no_poses.exit_code, 1);
  EXPECT_NE(no_poses.output.find("none.txt: file not found"), std::string::npos) << no_poses.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// edit-scene lists what it can edit, refuses a bad edit naming it before writing anything, and
// records the edits it made in the new dataset.
TEST(Cli, EditSceneListsRefusesAndRecords) {
  testing::ScratchDir dir;
  const std::string world = (dir / "world").string(), edited = (dir / "edited").string();
  ASSERT_EQ(Semap("synth --frames 2 --width 320 --height 97 --out " + world).exit_code, 0);
  const Result list = Semap("edit-scene " + world + " --list");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  const size_t row = list.output.find("parked_car");
  ASSERT_NE(row, std::string::npos) << list.output;
  const std::string car =
      std::to_string(std::stoi(list.output.substr(list.output.rfind('\n', row) + 1, row)));
  testing::WriteFile(dir / "bad.json", R"({"format": "semap-scene-edits", "version": 1,
    "edits": [{"op": "delete", "instance": )" +
                                           car + R"(}, {"op": "move", "instance": 60000}]})");
  const Result bad =
      Semap("edit-scene " + world + " --edits " + (dir / "bad.json").string() + " --out " + edited);
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("edit 1: unknown instance 60000"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(edited));
  testing::WriteFile(dir / "good.json", R"({"format": "semap-scene-edits", "version": 1,
    "edits": [{"op": "delete", "instance": )" +
                                            car + "}]}");
  const Result good = Semap("edit-scene " + world + " --edits " + (dir / "good.json").string() +
                            " --out " + edited);
  ASSERT_EQ(good.exit_code, 0) << good.output;
  const auto synth = nlohmann::json::parse(testing::ReadFile(dir / "edited/synth.json"));
  EXPECT_EQ(synth["options"]["scene_edits"]["edits"][0]["instance"], std::stoi(car));
  const auto instances =
      nlohmann::json::parse(testing::ReadFile(dir / "edited/world/instances.json"));
  EXPECT_EQ(instances["instances"][std::stoi(car) - 1].value("deleted", false), true);
}

// edit-mesh lists a labelled mesh's vehicles, deletes one, and writes the edited mesh with its
// edit list and report into the project.
TEST(Cli, EditMeshListsAndEdits) {
  testing::ScratchDir dir;
  const std::string world = (dir / "world").string(), project = (dir / "project").string();
  ASSERT_EQ(Semap("synth --frames 2 --width 320 --height 97 --out " + world).exit_code, 0);
  const std::string args = " " + project + " --dataset " + world + " --mesh world";
  const Result list = Semap("edit-mesh" + args + " --list");
  ASSERT_EQ(list.exit_code, 0) << list.output;
  const size_t row = list.output.find(" vehicle ");
  ASSERT_NE(row, std::string::npos) << list.output;
  const std::string car =
      std::to_string(std::stoi(list.output.substr(list.output.rfind('\n', row) + 1, row)));
  testing::WriteFile(dir / "edits.json", R"({"format": "semap-scene-edits", "version": 1,
    "edits": [{"op": "delete", "instance": )" +
                                             car + "}]}");
  const Result edited = Semap("edit-mesh" + args + " --edits " + (dir / "edits.json").string());
  ASSERT_EQ(edited.exit_code, 0) << edited.output;
  const auto report =
      nlohmann::json::parse(testing::ReadFile(dir / "project/scene_edits/report.json"));
  EXPECT_EQ(report["removed"][0], std::stoi(car));
  EXPECT_TRUE(fs::exists(dir / "project/scene_edits/labelled_mesh.ply"));
  EXPECT_TRUE(fs::exists(dir / "project/scene_edits/edits.json"));
  testing::WriteFile(dir / "insert.json", R"({"format": "semap-scene-edits", "version": 1,
    "edits": [{"op": "insert", "model": "van", "position": [0, 0, 5]}]})");
  const Result refused = Semap("edit-mesh" + args + " --edits " + (dir / "insert.json").string());
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.output.find("edit 0: insert needs a model library"), std::string::npos);
}

TEST(Cli, FuseNeedsDepthAndAWritableFolder) {
  testing::ScratchDir dir;
  const std::string world = (dir / "world").string();
  ASSERT_EQ(Semap("synth --frames 3 --out " + world).exit_code, 0);
  const Result no_depth = Semap("fuse " + world + " --out " + (dir / "p").string());
  EXPECT_EQ(no_depth.exit_code, 1);
  EXPECT_NE(no_depth.output.find("give --depth DIR or --gt-depth"), std::string::npos);
  testing::WriteFile(dir / "file", "x");
  const Result unwritable =
      Semap("fuse " + world + " --gt-depth --out " + (dir / "file" / "p").string());
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_NE(unwritable.output.find("cannot create folder"), std::string::npos) << unwritable.output;
  const Result ok =
      Semap("fuse " + world + " --gt-depth --voxel 0.2 --out " + (dir / "p").string());
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_TRUE(fs::exists(dir / "p/fusion/mesh.ply"));
  EXPECT_NE(ok.output.find("completeness_pct"), std::string::npos);
  // Ground-truth depth has no sigma maps: sigma weighting counts it as exact, the same mesh.
  const Result sigma = Semap("fuse " + world + " --gt-depth --voxel 0.2 --weighting sigma --out " +
                             (dir / "sigma").string());
  ASSERT_EQ(sigma.exit_code, 0) << sigma.output;
  EXPECT_EQ(testing::ReadFile(dir / "sigma/fusion/mesh.ply"),
            testing::ReadFile(dir / "p/fusion/mesh.ply"));
}

// The review's hostile inputs (issue 21), one of each kind, through the command a user would
// run: each is exit 1 naming the file and the problem, never a crash, a hang or exit 3.
TEST(Cli, HostileInputsAreErrorsNamingTheFile) {
  testing::ScratchDir dir;
  const std::string street = (dir / "street").string();
  ASSERT_EQ(Semap("synth --frames 3 --out " + street).exit_code, 0);
  const auto expect_error = [](const Result& r, const std::string& message) {
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
  };
  // A PNG whose header claims 100000x100000 pixels (used to abort the check stage, rc 134, and
  // to be exit 3 at frame 0): the check stage skips the frame naming it; opening the dataset
  // stops on it at frame 0.
  const auto claim_huge = [&](const char* frame) {
    const fs::path png = dir / "street/sequences/00/image_2" / frame;
    std::string bytes = testing::ReadFile(png);
    for (const int at : {16, 20}) {  // IHDR width and height, big-endian
      const char side[4] = {0, 1, static_cast<char>(0x86), static_cast<char>(0xA0)};
      bytes.replace(at, 4, side, 4);
    }
    testing::WriteFile(png, bytes);
  };
  const std::string claim = ".png: PNG header claims 100000x100000 pixels";
  claim_huge("000001.png");
  const Result check = Semap("run " + street + " --only check --out " + (dir / "p").string());
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_NE(
      check.output.find("frame 1 skipped: " + street + "/sequences/00/image_2/000001" + claim),
      std::string::npos)
      << check.output;
  claim_huge("000000.png");
  expect_error(Semap("depth " + street + " --out " + (dir / "depth").string()), "000000" + claim);
  // A PLY that claims 9e18 records of nothing (used to hang past SIGTERM).
  testing::WriteFile(dir / "junk.ply",
                     "ply\nformat binary_little_endian 1.0\nelement junk 9000000000000000000\n"
                     "element vertex 0\nproperty float x\nend_header\n");
  expect_error(Semap("simplify-mesh " + (dir / "junk.ply").string() + " --out " +
                     (dir / "out.ply").string()),
               "junk.ply");
  EXPECT_FALSE(fs::exists(dir / "out.ply"));
  // A dataset.json value of the wrong JSON type (used to leak a type_error, exit 3).
  testing::WriteFile(
      dir / "manifest/dataset.json",
      R"({"format":"semap-dataset","version":1,"intrinsics":{"fx":[]},"frames":[]})");
  expect_error(Semap("info " + (dir / "manifest").string()), "\"intrinsics.fx\" must be a number");
  // No valid depth in any frame (black images) used to end in "fusion/mesh.ply: write failed
  // (disk full?)": now the run finishes, the mesh is empty and the stages that need it say so.
  const std::string dark = (dir / "dark").string();
  ASSERT_EQ(Semap("synth --frames 3 --out " + dark).exit_code, 0);
  for (const char* side : {"image_2", "image_3"}) {
    for (const auto& image : fs::directory_iterator(dir / "dark/sequences/00" / side)) {
      cv::imwrite(image.path().string(), cv::Mat(376, 1241, CV_8UC3, cv::Scalar(0, 0, 0)));
    }
  }
  const Result no_depth = Semap("run " + dark + " --out " + (dir / "dark-project").string());
  EXPECT_EQ(no_depth.exit_code, 0) << no_depth.output;
  EXPECT_NE(no_depth.output.find("frame 0: no valid depth"), std::string::npos);
  EXPECT_NE(no_depth.output.find("semantic3d skipped, the fused mesh is empty"), std::string::npos)
      << no_depth.output;
  EXPECT_EQ(no_depth.output.find("disk full"), std::string::npos);
  // A folder name longer than the system allows (used to be a filesystem_error, exit 3).
  const std::string long_name = (dir / std::string(300, 'n')).string();
  expect_error(Semap("synth --frames 2 --out " + long_name), "File name too long");
}

// Hand labels end to end on the command line: a script labels two frames of a synthetic street
// into a project, they are exported, scored against the ground truth, used by the ground map
// and to train a classifier; a bad script writes nothing and names the frame and the op.
TEST(Cli, AnnotateScriptsExportAndHandLabelsAsALabelSource) {
  testing::ScratchDir dir;
  const std::string world = (dir / "world").string(), project = (dir / "labels").string();
  ASSERT_EQ(Semap("synth --frames 3 --out " + world).exit_code, 0);
  // Frame 0 from the ground truth with the sky painted over as road; frame 2 a polygon.
  testing::WriteFile(dir / "ops.json", R"({"format": "semap-annotation-script", "version": 1,
    "frames": [{"frame": 0, "from": "gt",
                "ops": [{"op": "polygon",
                         "points": [[-0.5, -0.5], [1240.5, -0.5], [1240.5, 19.5], [-0.5, 19.5]],
                         "label": 0}]},
               {"frame": "000002", "from": "empty",
                "ops": [{"op": "polygon",
                         "points": [[-0.5, 199.5], [1240.5, 199.5], [1240.5, 375.5], [-0.5, 375.5]],
                         "label": 0}, {"op": "undo"}, {"op": "redo"}]}]})");
  const Result run = Semap("annotate " + world + " --project " + project + " --script " +
                           (dir / "ops.json").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const cv::Mat frame0 =
      cv::imread(project + "/annotations/labels/000000.png", cv::IMREAD_UNCHANGED);
  const cv::Mat gt0 =
      cv::imread(world + "/sequences/00/gt_labels/000000.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(frame0.empty());
  ASSERT_FALSE(gt0.empty());
  // The top 20 rows became road (0); everything else is the ground truth.
  EXPECT_EQ(cv::countNonZero(frame0.rowRange(0, 20) != 0), 0);
  EXPECT_EQ(cv::countNonZero(frame0.rowRange(20, 376) != gt0.rowRange(20, 376)), 0);
  EXPECT_FALSE(fs::exists(project + "/annotations/labels/000001.png"));  // not labelled

  const Result exported = Semap("export-labels " + project + " --out " + (dir / "export").string());
  ASSERT_EQ(exported.exit_code, 0) << exported.output;
  EXPECT_EQ(cv::imread((dir / "export/index/000002.png").string(), cv::IMREAD_UNCHANGED)
                .at<uint8_t>(300, 600),
            0);
  EXPECT_EQ(cv::imread((dir / "export/instances/000000.png").string(), cv::IMREAD_UNCHANGED).type(),
            CV_16UC1);
  const auto frames = nlohmann::json::parse(testing::ReadFile(dir / "export/frames.json"));
  EXPECT_EQ(frames["frames"].size(), 2u);

  // Hand labels against the ground truth: frame 0 differs exactly in the sky rows.
  const Result scored = Semap("eval-labels --project " + project +
                              " --gt gt --pred annotations --labelset road13 --allow-missing");
  ASSERT_EQ(scored.exit_code, 0) << scored.output;
  EXPECT_NE(scored.output.find("skipped"), std::string::npos);  // frame 1 has no hand labels
  const Result map = Semap("groundmap " + project + " --poses dataset --labels annotations");
  ASSERT_EQ(map.exit_code, 0) << map.output;
  EXPECT_NE(map.output.find("\"frames\": 2"), std::string::npos) << map.output;
  const Result octree =
      Semap("octree " + project +
            " --gt-depth --poses dataset --labels "
            "annotations --octree-resolution 0.4 --octree-stride 8 --octree-no-crf");
  ASSERT_EQ(octree.exit_code, 0) << octree.output;
  const auto tree = nlohmann::json::parse(octree.output.substr(octree.output.find("{\n")));
  EXPECT_EQ(tree["frames"], 3);  // frame 1 inserts occupancy only
  EXPECT_GT(tree["labelled_points"].get<int>(), 0);
  EXPECT_LT(tree["labelled_points"].get<int>(), tree["points"].get<int>());
  const Result trained = Semap("train --dataset " + project + " --labels annotations --out " +
                               (dir / "m.semapseg").string() +
                               " --textons 8 --trees 2 --max-depth 6 --pixels-per-image 500");
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  EXPECT_NE(trained.output.find("\"images\": 2"), std::string::npos) << trained.output;

  // A bad script: nothing is written, the message names the frame and the op.
  testing::WriteFile(dir / "bad.json", R"({"format": "semap-annotation-script", "version": 1,
    "frames": [{"frame": 1, "ops": [{"op": "flood", "x": 10, "y": 10, "label": 1},
                                    {"op": "flood", "x": 10, "y": 10, "label": 99}]}]})");
  const Result bad = Semap("annotate " + world + " --script " + (dir / "bad.json").string() +
                           " --out " + (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("frame 000001, op 1: label 99 is not a class"), std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(Cli, TrainsTheNetworkUnaryAndLabelsWithIt) {
  testing::ScratchDir dir;
  const std::string world = (dir / "world").string(), model = (dir / "fcn.semapseg").string();
  ASSERT_EQ(Semap("synth --frames 6 --out " + world).exit_code, 0);
  const std::string train = "train --dataset " + world +
                            " --kind fcn --steps 150 --learning-rate 0.01 --width 8 --scale 0.25 "
                            "--crop-width 128 --crop-height 64 --out " +
                            model;
  const Result trained = Semap(train);
  ASSERT_EQ(trained.exit_code, 0) << trained.output;
  const nlohmann::json summary = PrintedJson(trained);
  EXPECT_EQ(summary["training"]["steps"], 150);
  EXPECT_EQ(summary["options"]["kind"], "fcn");
  // The model file records the command that made it.
  EXPECT_NE(testing::ReadFile(model).find("\"command\":\"semap " + train + "\""),
            std::string::npos);

  const Result labelled =
      Semap("label " + world + " --model " + model + " --out " + (dir / "labels").string());
  ASSERT_EQ(labelled.exit_code, 0) << labelled.output;
  // Measured 88.1 % on the frames it was trained on (a network this small, 150 steps, with the
  // default photometric jitter), 87.4 % with one pass (--test-scales 1); without the jitter 89.2
  // and 89.0 %.
  EXPECT_GT(PrintedJson(labelled)["scores"]["unary"]["global_pct"].get<double>(), 80.0);
  // The option before the dataset: a list option takes no further words.
  const Result one = Semap("label --test-scales 1 " + world + " --model " + model + " --out " +
                           (dir / "one").string());
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_GT(PrintedJson(one)["scores"]["unary"]["global_pct"].get<double>(), 80.0);
  EXPECT_NE(testing::ReadFile(dir / "one" / "scores" / "000000.npz"),
            testing::ReadFile(dir / "labels" / "scores" / "000000.npz"));
  const Result bad = Semap("label " + world + " --model " + model + " --test-scales 0.75,9 --out " +
                           (dir / "bad").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("test scale 9 is outside [0.25, 2]"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));

  const Result depth = Semap("train --dataset " + world + " --kind fcn --gt-depth --out " + model);
  EXPECT_EQ(depth.exit_code, 1);
  EXPECT_NE(depth.output.find("the fcn unary takes no depth cues"), std::string::npos)
      << depth.output;
}

TEST(Cli, EvalLabelsOnCamvidGroundTruth) {
  SEMAP_REQUIRE_SHARED_DATA("camvid/valannot");
  const fs::path camvid = testing::SharedDataDir() / "camvid";
  testing::ScratchDir dir;
  const Result self =
      Semap("eval-labels --labelset camvid11 --gt " + (camvid / "valannot").string() + " --pred " +
            (camvid / "valannot").string() + " --out " + (dir / "self.json").string());
  ASSERT_EQ(self.exit_code, 0) << self.output;
  EXPECT_NE(self.output.find("mean IoU 100.00 %"), std::string::npos) << self.output;
  const auto j = nlohmann::json::parse(testing::ReadFile(dir / "self.json"));
  EXPECT_EQ(j["summary"]["global_accuracy"], 1.0);
  EXPECT_EQ(j["frames"].size(), 101u);

  // --by-drive: the train split's three drives, each scored alone (issue 20).
  const Result drives = Semap(
      "eval-labels --labelset camvid11 --by-drive --gt " + (camvid / "trainannot").string() +
      " --pred " + (camvid / "trainannot").string() + " --out " + (dir / "drives.json").string());
  ASSERT_EQ(drives.exit_code, 0) << drives.output;
  EXPECT_NE(drives.output.find("0006R0               101  100.0 %"), std::string::npos)
      << drives.output;
  const auto d = nlohmann::json::parse(testing::ReadFile(dir / "drives.json"))["drives"];
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d["0001TP"]["summary"]["frames"], 62);
  EXPECT_EQ(d["0006R0"]["summary"]["frames"], 101);
  EXPECT_EQ(d["0016E5"]["summary"]["frames"], 204);

  // Three frames predicted as their ground truth shifted 8 px right, as palette colour PNGs
  // (index 11, void, is black), plus a fourth ground-truth frame without prediction.
  const cv::Mat palette = cv::imread((camvid / "palette11.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(palette.cols, 256);
  int copied = 0;
  for (const auto& entry : fs::directory_iterator(camvid / "valannot")) {
    fs::create_directories(dir / "gt");
    fs::copy_file(entry.path(), dir / "gt" / entry.path().filename());
    if (++copied == 4) break;
    const cv::Mat gt = cv::imread(entry.path().string(), cv::IMREAD_UNCHANGED);
    cv::Mat color(gt.size(), CV_8UC3, cv::Scalar(0, 0, 0));
    for (int r = 0; r < gt.rows; ++r) {
      for (int c = 8; c < gt.cols; ++c) {
        color.at<cv::Vec3b>(r, c) = palette.at<cv::Vec3b>(0, gt.at<uint8_t>(r, c - 8));
      }
    }
    fs::create_directories(dir / "pred");
    ASSERT_TRUE(cv::imwrite((dir / "pred" / entry.path().filename()).string(), color));
  }
  const std::string args = "eval-labels --labelset camvid11 --gt " + (dir / "gt").string() +
                           " --pred " + (dir / "pred").string();
  const Result missing = Semap(args);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("has no prediction for 1 of 4 ground-truth frames"),
            std::string::npos)
      << missing.output;
  const Result shifted = Semap(args + " --allow-missing --out " + (dir / "shifted.json").string());
  ASSERT_EQ(shifted.exit_code, 0) << shifted.output;
  const auto s = nlohmann::json::parse(testing::ReadFile(dir / "shifted.json"))["summary"];
  EXPECT_EQ(s["frames"], 3);
  // An 8 px shift keeps most of the large regions (road, sky, building): measured global
  // accuracy 0.895 and mean IoU 0.611 (thin poles and signs suffer most); both must drop.
  EXPECT_LT(s["global_accuracy"].get<double>(), 0.99);
  EXPECT_GT(s["global_accuracy"].get<double>(), 0.7);
  EXPECT_LT(s["mean_iou"].get<double>(), s["global_accuracy"].get<double>());

  const fs::path victim = fs::directory_iterator(dir / "pred")->path();
  const cv::Mat full = cv::imread(victim.string(), cv::IMREAD_COLOR);
  ASSERT_TRUE(cv::imwrite(victim.string(), full(cv::Rect(0, 0, full.cols - 1, full.rows))));
  const Result size = Semap(args + " --allow-missing");
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_NE(size.output.find(victim.string() + ": is 479x360 but its ground truth"),
            std::string::npos)
      << size.output;
}

}  // namespace
}  // namespace semap
