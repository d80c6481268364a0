#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/dataset.h"
#include "io/project.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/semantic3d_sequence.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

void AddLabelMeshCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "label-mesh",
      "Label the faces and vertices of the project's fused mesh from the frames' labels, by "
      "face vote or a CRF on the mesh: PROJECT/semantic3d/labelled_mesh.ply");
  struct Args {
    ProjectArgs in;
    std::string mesh, labels = "auto";
    Semantic3dOptions options;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder (writes PROJECT/semantic3d)");
  cmd->add_option("--mesh", args->mesh, "mesh to label (default: PROJECT/fusion/mesh.ply)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--labelset", args->options.label_set,
                  "label set of the frame labels (default: the dataset's ground truth's)");
  AddSemantic3dOptions(*cmd, args->options, args->labels, "");
  cmd->callback([args] {
    const fs::path project = args->in.project;
    const Dataset dataset = OpenCommandDataset(project, args->in.dataset);
    const std::vector<Pose> poses = CommandPoses(args->in.poses, dataset, project);
    std::tie(args->options.first_frame, args->options.end_frame) = ParseFrameRange(args->in.frames);
    const FrameLabelSource source = ResolveLabelSource(args->labels, project, dataset);
    const fs::path mesh =
        args->mesh.empty() ? ProjectLayout(project).FusionMesh() : fs::path(args->mesh);
    if (!fs::exists(mesh)) {
      throw Error(mesh, "does not exist; run the fusion stage or give --mesh FILE");
    }
    TerminalProgress progress;
    const Semantic3dSummary s =
        LabelMeshSequence(dataset, poses, mesh, source, args->options,
                          ProjectLayout(project).StageDir(stage_names::kSemantic3d), progress);
    nlohmann::json j = s.ToJson();
    j["labels"] = source.Describe();
    std::printf("%s\n", j.dump(2).c_str());
  });
}

void AddProjectLabelsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "project-labels",
      "Render the labelled mesh into every frame's left camera (z-buffer): one consistent label "
      "image per frame, DIR/%06d.png (class index) and DIR/color/%06d.png");
  struct Args {
    ProjectArgs in;
    std::string mesh, out, label_set;
    double max_depth_m = 30;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder");
  cmd->add_option("--out", args->out, "folder for the label images")->required();
  cmd->add_option("--mesh", args->mesh,
                  "labelled mesh (default: PROJECT/semantic3d/labelled_mesh.ply)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--labelset", args->label_set,
                  "label set of the mesh (default: the dataset's ground truth's)");
  cmd->add_option("--max-depth", args->max_depth_m,
                  "surfaces deeper than this are not drawn (void), metres")
      ->capture_default_str();
  cmd->callback([args] {
    const fs::path project = args->in.project;
    const Dataset dataset = OpenCommandDataset(project, args->in.dataset);
    const std::vector<Pose> poses = CommandPoses(args->in.poses, dataset, project);
    const LabelSet labels = ResolveLabelSet(dataset, args->label_set);
    const fs::path mesh_path =
        args->mesh.empty() ? ProjectLayout(project).LabelledMesh() : fs::path(args->mesh);
    if (!fs::exists(mesh_path)) {
      throw Error(mesh_path, "does not exist; run 'semap label-mesh' or give --mesh FILE");
    }
    const LabelledMesh mesh = ReadLabelledMesh(mesh_path, labels);
    auto [first, end] = ParseFrameRange(args->in.frames);
    if (end < 0 || end > dataset.size()) end = dataset.size();
    std::vector<int> frames;
    for (int i = first; i < end; ++i) frames.push_back(i);
    TerminalProgress progress;
    const std::vector<std::string> written = ProjectLabelsSequence(
        dataset, poses, mesh.mesh, frames, args->max_depth_m, labels, args->out, progress);
    std::printf("%zu label images in %s\n", written.size() / 2, args->out.c_str());
  });
}

}  // namespace semap::app
