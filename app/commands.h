#pragma once
// Each subcommand of `semap` registers itself on the CLI11 app; its callback throws
// semap::Error for bad input, which main() turns into a message and exit code 1.

#include <CLI/CLI.hpp>

namespace semap {
struct OctreeSequenceOptions;
}

namespace semap::app {

void AddInfoCommand(CLI::App& app);
void AddSynthCommand(CLI::App& app);
void AddEditSceneCommand(CLI::App& app);
void AddRunCommand(CLI::App& app);
/// workflow (app/cmd_workflow.cc): a Snakemake workflow over drives, local or on Slurm.
void AddWorkflowCommand(CLI::App& app);
void AddDemoCommand(CLI::App& app);
void AddDepthCommand(CLI::App& app);
void AddEvalDepthCommand(CLI::App& app);
void AddEvalLabelsCommand(CLI::App& app);
void AddOdometryCommand(CLI::App& app);
void AddEvalOdometryCommand(CLI::App& app);
void AddFuseCommand(CLI::App& app);
/// octree (app/cmd_octree.cc); its --octree-* flags are shared with `run`.
void AddOctreeCommand(CLI::App& app);
void AddOctreeOptions(CLI::App& cmd, OctreeSequenceOptions& options);
/// groundmap (app/cmd_groundmap.cc): the overhead ground-plane map.
void AddGroundmapCommand(CLI::App& app);
/// label-mesh, export-gt, propagate, simplify-mesh: the labelled 3D model (app/cmd_semantic3d.cc).
void AddLabelMeshCommand(CLI::App& app);
void AddExportGtCommand(CLI::App& app);
void AddEditMeshCommand(CLI::App& app);
void AddPropagateCommand(CLI::App& app);
void AddSimplifyMeshCommand(CLI::App& app);
/// train, label: the unary pixel classifier (app/cmd_segmentation.cc).
/// argv: recorded in the model file as the command that made it.
void AddTrainCommand(CLI::App& app, int argc, char** argv);
void AddLabelCommand(CLI::App& app);
void AddCrfCommand(CLI::App& app);
/// set-crf (app/cmd_crf.cc); argv: recorded in the model with the parameters.
void AddSetCrfCommand(CLI::App& app, int argc, char** argv);
/// train-recursive, recursive: the online recursive labeller (app/cmd_recursive.cc).
void AddTrainRecursiveCommand(CLI::App& app);
void AddRecursiveCommand(CLI::App& app);
/// view, render (app/cmd_view.cc, built when the viewer is: SEMAP_WITH_UI).
void AddViewCommands(CLI::App& app, int argc, char** argv);

}  // namespace semap::app
