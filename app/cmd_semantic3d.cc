#include <cstdio>
#include <filesystem>

#include "cli_options.h"
#include "commands.h"
#include "core/error.h"
#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/ply.h"
#include "io/project.h"
#include "pipeline/export_stage.h"
#include "semantic3d/gt_export.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/mesh_scene_edit.h"
#include "semantic3d/propagation.h"
#include "semantic3d/semantic3d_sequence.h"
#include "semantic3d/simplify.h"
#include "terminal_progress.h"

namespace semap::app {
namespace fs = std::filesystem;

namespace {

// The mesh and poses of a command taking --mesh FILE|world: "world" is a synthetic dataset's
// world mesh, which lies in the dataset's frame and so is seen from the dataset's poses unless
// --poses says otherwise; "" is `fallback`. Throws semap::Error naming a missing mesh.
struct ModelAndPoses {
  fs::path mesh;
  std::vector<Pose> poses;
};
ModelAndPoses ResolveModel(const ProjectArgs& in, const std::string& mesh_arg,
                           const fs::path& fallback, const Dataset& dataset,
                           const char* missing_hint) {
  const bool world = mesh_arg == "world";
  ModelAndPoses out;
  out.poses = CommandPoses(world && in.poses == ProjectArgs{}.poses ? "dataset" : in.poses, dataset,
                           in.project);
  if (world) {
    if (!dataset.world_mesh()) throw Error(dataset.root(), "has no world mesh (not synthetic)");
    out.mesh = *dataset.world_mesh();
  } else {
    out.mesh = mesh_arg.empty() ? fallback : fs::path(mesh_arg);
  }
  if (!fs::exists(out.mesh)) throw Error(out.mesh, std::string("does not exist; ") + missing_hint);
  return out;
}

// The labelled mesh a project command works on (ResolveModel, defaulting to the one export-gt
// renders), with its dataset, label set and poses.
struct ProjectMesh {
  ProjectLayout layout{""};
  Dataset dataset;
  LabelSet labels;
  fs::path mesh;
  std::vector<Pose> poses;
};
ProjectMesh OpenProjectMesh(const ProjectArgs& in, const std::string& mesh_arg,
                            const std::string& label_set) {
  ProjectMesh out{
      ProjectLayout(in.project), OpenCommandDataset(in.project, in.dataset), {}, {}, {}};
  out.labels = ResolveLabelSet(out.dataset, label_set);
  auto [mesh, poses] = ResolveModel(in, mesh_arg, ProjectExportMesh(out.layout), out.dataset,
                                    "run 'semap label-mesh' or give --mesh FILE");
  out.mesh = std::move(mesh);
  out.poses = std::move(poses);
  return out;
}

}  // namespace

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

void AddExportGtCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "export-gt",
      "Per-frame ground truth from a labelled 3D model: the mesh rendered into every frame's "
      "left camera with an exact z-buffer, DIR/labels/%06d.png (class index), "
      "DIR/instances/%06d.png (16-bit), DIR/depth/%06d.pfm, DIR/color/%06d.png and "
      "DIR/export.json; the frames' 2D hand labels override the projection");
  struct Args {
    ProjectArgs in;
    std::string mesh, out, label_set, depth;
    GtExportOptions options;
    bool overrides = true;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder");
  cmd->add_option("--out", args->out, "folder for the ground truth")->required();
  cmd->add_option("--mesh", args->mesh,
                  "labelled mesh: a PLY with face labels, or 'world' for a synthetic dataset's "
                  "world mesh (default: PROJECT/annotations/mesh_labels.ply when it exists, "
                  "else PROJECT/semantic3d/labelled_mesh.ply)");
  cmd->add_option("--labelset", args->label_set,
                  "label set of the mesh (default: the dataset's ground truth's)");
  cmd->add_option("--max-depth", args->options.max_depth_m,
                  "surfaces deeper than this are not drawn (void), metres")
      ->capture_default_str();
  cmd->add_option("--depth-check", args->options.depth_check_m,
                  "void where the rendered depth and the frame's own depth differ by more than "
                  "this, metres (0: off)")
      ->capture_default_str();
  cmd->add_option("--depth", args->depth,
                  "the frames' depth maps %06d.pfm for --depth-check (default: the project's "
                  "depth stage)");
  cmd->add_option("--holes", args->options.hole_max_edges,
                  "boundary loops of the mesh up to this many edges are holes and give void "
                  "(0: none)")
      ->capture_default_str();
  cmd->add_flag("!--no-overrides", args->overrides,
                "ignore the frames' 2D hand labels (PROJECT/annotations)");
  cmd->callback([args] {
    const auto [layout, dataset, labels, mesh_path, poses] =
        OpenProjectMesh(args->in, args->mesh, args->label_set);
    const LabelledMesh mesh = ReadLabelledMesh(mesh_path, labels);
    auto [first, end] = ParseFrameRange(args->in.frames);
    if (end < 0 || end > dataset.size()) end = dataset.size();
    std::vector<int> frames;
    for (int i = first; i < end; ++i) frames.push_back(i);

    const GtExportInputs inputs = ProjectExportInputs(
        layout, labels, dataset.image_size(), args->options,
        args->depth.empty() ? layout.DepthDir() : fs::path(args->depth), args->overrides);
    TerminalProgress progress;
    const GtExportSummary s = ExportGroundTruth(dataset, poses, mesh.mesh, frames, args->options,
                                                labels, inputs, args->out, progress);
    nlohmann::json j = s.ToJson();
    j.erase("per_frame");
    j["mesh"] = mesh_path.string();
    std::printf("%s\n", j.dump(2).c_str());
  });
}

void AddPropagateCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "propagate",
      "Label one frame, pre-label its neighbours: the frame's labels lifted onto the 3D model "
      "(face vote) and rendered into other frames (the layout of export-gt); with ground truth, "
      "the agreement per frame distance");
  struct Args {
    ProjectArgs in;
    std::string mesh, out, label_set, labels = "annotations";
    int frame = 0, radius = 10;
    GtExportOptions options;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder");
  cmd->add_option("--frame", args->frame, "the labelled frame")->required();
  cmd->add_option("--labels", args->labels,
                  "its labels: annotations (hand labels) | gt | project | a folder with "
                  "index/%06d.png")
      ->capture_default_str();
  cmd->add_option("--radius", args->radius, "pre-label the frames up to this many frames away")
      ->capture_default_str();
  cmd->add_option("--out", args->out, "folder for the pre-labels (export-gt's layout)")->required();
  cmd->add_option("--mesh", args->mesh,
                  "the 3D model (default: the project's fused mesh; 'world' for a synthetic "
                  "dataset's world mesh)");
  cmd->add_option("--labelset", args->label_set,
                  "label set (default: the dataset's ground truth's)");
  cmd->add_option("--max-depth", args->options.max_depth_m,
                  "surfaces deeper than this neither take nor give labels, metres")
      ->capture_default_str();
  cmd->callback([args] {
    const fs::path project = args->in.project;
    const ProjectLayout layout(project);
    const Dataset dataset = OpenCommandDataset(project, args->in.dataset);
    const LabelSet labels = ResolveLabelSet(dataset, args->label_set);
    const auto [mesh_path, poses] = ResolveModel(args->in, args->mesh, layout.FusionMesh(), dataset,
                                                 "run the fusion stage or give --mesh FILE");
    if (args->radius < 0) throw Error("--radius must be >= 0");
    std::vector<int> targets;
    for (int f = std::max(0, args->frame - args->radius);
         f <= std::min(dataset.size() - 1, args->frame + args->radius); ++f) {
      targets.push_back(f);
    }
    const FrameLabelSource source = ResolveLabelSource(args->labels, project, dataset);
    TerminalProgress progress;
    const PropagationSummary s =
        PropagateFrameLabels(dataset, poses, ReadPlyMesh(mesh_path), args->frame, source, targets,
                             args->options, labels, args->out, progress);
    nlohmann::json j = s.ToJson();
    j["mesh"] = mesh_path.string();
    j["labels"] = source.Describe();
    std::printf("%s\n", j.dump(2).c_str());
  });
}

void AddSimplifyMeshCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "simplify-mesh",
      "Label-preserving simplification of a labelled mesh (CGAL edge collapse): label "
      "boundaries, borders and fusion tile seams are kept exactly, every face keeps its label");
  struct Args {
    std::string in, out, label_set = "road13";
    SimplifyOptions options;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("MESH", args->in, "labelled mesh PLY (face labels, optionally instances)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "the simplified labelled mesh PLY")->required();
  cmd->add_option("--labelset", args->label_set, "label set of the mesh")->capture_default_str();
  cmd->add_option("--ratio", args->options.face_ratio, "share of the faces to keep, (0, 1]")
      ->capture_default_str();
  cmd->add_option("--tile", args->options.tile_m,
                  "fusion tile side whose seams are kept, metres (0: none)")
      ->capture_default_str();
  cmd->callback([args] {
    const LabelSet labels = LabelSet::Load(args->label_set);
    const LabelledMesh in = ReadLabelledMesh(args->in, labels);
    SimplifySummary summary;
    const TriangleMesh out = SimplifyLabelledMesh(in.mesh, args->options, &summary);
    const uint8_t void_id = labels.has_void() ? labels.void_id() : 255;
    std::vector<uint8_t> vertex_labels(out.vertices.size(), void_id);
    for (size_t f = 0; f < out.faces.size(); ++f) {
      for (int k = 0; k < 3; ++k) vertex_labels[out.faces[f][k]] = out.face_labels[f];
    }
    WriteLabelledMesh(args->out, out, out.face_labels, vertex_labels,
                      std::vector<float>(out.faces.size(), 1.0F), labels, out.face_instances);
    std::printf("%s\n", summary.ToJson().dump(2).c_str());
  });
}

void AddEditMeshCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "edit-mesh",
      "Edit a reconstructed scene: move, turn, delete or duplicate the vehicles of the "
      "project's labelled mesh (connected components of vehicle faces), cover the ground they "
      "leave with a patch labelled from around it (or void), and write "
      "PROJECT/scene_edits/labelled_mesh.ply; semap export-gt --mesh then gives every frame");
  struct Args {
    ProjectArgs in;
    std::string mesh, edits, out, label_set;
    MeshSceneEditOptions options;
    bool list = false, void_vacated = false;
    double max_depth_m = 30;
  };
  auto args = std::make_shared<Args>();
  AddProjectArgs(*cmd, args->in, "project folder");
  cmd->add_option("--edits", args->edits, "edit list (semap-scene-edits JSON; no insert)");
  cmd->add_option("--mesh", args->mesh,
                  "labelled mesh to edit (default: PROJECT/annotations/mesh_labels.ply when it "
                  "exists, else PROJECT/semantic3d/labelled_mesh.ply), or 'world'");
  cmd->add_option("--labelset", args->label_set,
                  "label set of the mesh (default: the dataset's ground truth's)");
  cmd->add_option("--out", args->out,
                  "edited mesh (default: PROJECT/scene_edits/labelled_mesh.ply)");
  cmd->add_flag("--list", args->list,
                "list the mesh's vehicles (with --any-class every instance) instead of editing");
  cmd->add_flag("--void", args->void_vacated,
                "cover the ground a vehicle leaves with void instead of its surroundings' class");
  cmd->add_flag("--any-class", args->options.any_class, "edit instances of any class");
  cmd->add_option("--min-faces", args->options.min_faces,
                  "a vehicle is a connected part of at least this many vehicle faces")
      ->capture_default_str();
  cmd->add_option("--min-extent", args->options.min_extent_m,
                  "and at least this long across (bounding box diagonal), metres")
      ->capture_default_str();
  cmd->add_option("--max-depth", args->max_depth_m,
                  "depth range of the vacated-pixel count (as export-gt's), metres")
      ->capture_default_str();
  cmd->callback([args] {
    const auto [layout, dataset, labels, mesh_path, poses] =
        OpenProjectMesh(args->in, args->mesh, args->label_set);
    LabelledMesh in = ReadLabelledMesh(mesh_path, labels);
    args->options.fill_vacated = !args->void_vacated;
    if (args->list) {
      std::printf("%6s  %-15s %7s  %27s  %16s\n", "id", "class", "faces", "centre x y z (m)",
                  "size x y z (m)");
      for (const MeshInstance& m : LabelMeshVehicles(in.mesh, labels, args->options)) {
        if (!m.vehicle && !args->options.any_class) continue;
        const Eigen::Vector3d c = (m.lo + m.hi) / 2, size = m.hi - m.lo;
        std::printf("%6u  %-15s %7zu  %8.2f %8.2f %8.2f  %5.2f %5.2f %5.2f\n", m.id,
                    labels.at(m.label).name.c_str(), m.faces, c.x(), c.y(), c.z(), size.x(),
                    size.y(), size.z());
      }
      return;
    }
    if (args->edits.empty())
      throw CLI::ValidationError("edit-mesh", "--edits is required (or --list)");
    const SceneEdits edits = SceneEdits::Load(args->edits);
    TriangleMesh before = in.mesh;
    LabelMeshVehicles(before, labels, args->options);  // the ids the edits name
    TriangleMesh after = before;
    const MeshSceneEditReport report = ApplyMeshSceneEdits(after, edits, labels, args->options);
    for (const std::string& w : report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    const fs::path out = args->out.empty() ? layout.EditedMesh() : fs::path(args->out);
    const VacatedPixels vacated = CountVacatedPixels(dataset, poses, before, after, report.removed,
                                                     labels, args->max_depth_m);
    nlohmann::json j = report.ToJson();
    j["mesh"] = mesh_path.string();
    j["out"] = out.string();
    j["faces"] = {{"before", before.num_faces()}, {"after", after.num_faces()}};
    j["vacated"] = vacated.ToJson();
    WriteLabelledMesh(out, after, labels);
    if (args->out.empty()) {
      WriteTextFileAtomically(layout.EditedMeshEdits(), edits.ToJson().dump(1) + "\n");
      WriteTextFileAtomically(layout.EditedMeshReport(), j.dump(1) + "\n");
    }
    std::printf("%s\n", j.dump(2).c_str());
  });
}

}  // namespace semap::app
