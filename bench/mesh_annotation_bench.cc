// 3D labelling on a real-sized mesh: the tools' face selections and edits (edit/mesh_ops.h) and
// the session's journalled apply (ui/workspace/mesh_annotation.h) on a project's fused mesh,
// seen from one of its frames. The project defaults to out/demo (`semap demo`: 1.28 M faces);
// set SEMAP_BENCH_PROJECT to use another.
//   build/release/bench/semap_bench_mesh_annotation
// docs/annotation.md has the figures.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include "edit/mesh_ops.h"
#include "io/dataset.h"
#include "io/ply.h"
#include "io/project.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/semantic3d_sequence.h"
#include "ui/workspace/mesh_annotation.h"

namespace semap {
namespace {
namespace fs = std::filesystem;

constexpr int kFrame = 50;

struct Fixture {
  fs::path project;
  Dataset dataset;
  TriangleMesh mesh;
  std::unique_ptr<MeshTopology> topology;
  MeshAnnotation annotation;
  MeshView view;
  int road_face = -1;  // the face at the bottom centre of the view
  LabelSet labels = LabelSet::Load("road13");
};

Fixture* Load() {
  static std::optional<Fixture> fixture;
  static bool tried = false;
  if (tried) return fixture ? &*fixture : nullptr;
  tried = true;
  const char* env = std::getenv("SEMAP_BENCH_PROJECT");
  const fs::path dir = env != nullptr ? env : "out/demo";
  const ProjectLayout layout(dir);
  if (!fs::exists(layout.FusionMesh())) {
    std::fprintf(stderr, "skipped: %s has no fused mesh (run `semap demo` first)\n", dir.c_str());
    return nullptr;
  }
  const Project project = Project::Open(dir);
  Dataset dataset = Dataset::Open(project.dataset()["path"].get<std::string>());
  const std::vector<Pose> poses = PoseSource{}.Resolve(&project, &dataset);
  fixture.emplace(Fixture{dir, std::move(dataset), ReadPlyMesh(layout.FusionMesh())});
  Fixture& f = *fixture;
  f.topology = std::make_unique<MeshTopology>(f.mesh);
  f.annotation.labels.assign(f.mesh.num_faces(), f.labels.void_id());
  f.annotation.instances.assign(f.mesh.num_faces(), 0);
  f.view.camera = f.dataset.rig().left;
  f.view.cam_from_world = LeftCamFromWorld(f.dataset, poses.at(kFrame));
  f.view.face_ids =
      RenderFaceBuffer(f.mesh, f.view.camera, f.view.cam_from_world, FaceBufferOptions{}).face;
  f.road_face = f.view.face_ids.at<int>(f.view.camera.height - 10, f.view.camera.width / 2);
  std::fprintf(stderr, "%s: %zu faces, frame %d, road face %d\n", layout.FusionMesh().c_str(),
               f.mesh.num_faces(), kFrame, f.road_face);
  return &f;
}

void Report(benchmark::State& state, const std::vector<int>& faces) {
  state.counters["faces"] = static_cast<double>(faces.size());
}

void BM_Topology(benchmark::State& state) {
  Fixture* f = Load();
  if (f == nullptr) return state.SkipWithError("no project");
  for (auto _ : state) benchmark::DoNotOptimize(MeshTopology(f->mesh));
  state.counters["mesh_faces"] = static_cast<double>(f->mesh.num_faces());
}

// The view's face buffer: rendered when the view stops moving, before the brush or lasso.
void BM_ViewFaceBuffer(benchmark::State& state) {
  Fixture* f = Load();
  if (f == nullptr) return state.SkipWithError("no project");
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        RenderFaceBuffer(f->mesh, f->view.camera, f->view.cam_from_world, FaceBufferOptions{}));
  }
}

// One whole op: the selection and the patch (ComputeMeshEdit).
void RunOp(benchmark::State& state, const MeshOp& op) {
  Fixture* f = Load();
  if (f == nullptr) return state.SkipWithError("no project");
  FacePatch patch;
  for (auto _ : state) {
    patch = ComputeMeshEdit(*f->topology, f->annotation, op, f->labels, &f->view);
    benchmark::DoNotOptimize(patch);
  }
  Report(state, patch.faces);
}

MeshOp Lasso(bool through) {
  MeshOp op;
  op.kind = MeshOp::Kind::kLasso;
  op.points = {{300, 120}, {900, 120}, {900, 370}, {300, 370}};  // a third of the frame
  op.through = through;
  op.label = 0;
  return op;
}

MeshOp Brush(bool through) {
  MeshOp op;
  op.kind = MeshOp::Kind::kBrush;
  for (int k = 0; k < 10; ++k) op.points.emplace_back(400 + 40 * k, 300);  // a 360 px stroke
  op.radius = 20;
  op.through = through;
  op.label = 0;
  return op;
}

void BM_Lasso(benchmark::State& state) { RunOp(state, Lasso(false)); }
void BM_LassoThrough(benchmark::State& state) { RunOp(state, Lasso(true)); }
void BM_Brush(benchmark::State& state) { RunOp(state, Brush(false)); }
void BM_BrushThrough(benchmark::State& state) { RunOp(state, Brush(true)); }

void BM_Fill(benchmark::State& state) {
  Fixture* f = Load();
  if (f == nullptr) return state.SkipWithError("no project");
  MeshOp op;
  op.kind = MeshOp::Kind::kFill;  // every face is void: the road's whole connected component
  op.face = f->road_face;
  op.label = 0;
  RunOp(state, op);
}

void BM_PlaneGrow(benchmark::State& state) {
  Fixture* f = Load();
  if (f == nullptr) return state.SkipWithError("no project");
  MeshOp op;
  op.kind = MeshOp::Kind::kPlane;
  op.face = f->road_face;
  op.angle_deg = 10;
  op.distance = 0.1;
  op.label = 0;
  RunOp(state, op);
}

// The session's apply: the op, its journal line (synced to the disk) and the undo step.
void BM_SessionFill(benchmark::State& state) {
  Fixture* f = Load();
  if (f == nullptr) return state.SkipWithError("no project");
  const fs::path scratch = fs::temp_directory_path() / "semap_bench_mesh_annotation";
  fs::remove_all(scratch);
  ui::MeshAnnotationSession session({.project = scratch,
                                     .labels = f->labels,
                                     .source = ProjectLayout(f->project).FusionMesh(),
                                     .autosave_ms = 0});
  MeshOp op;
  op.kind = MeshOp::Kind::kFill;
  op.face = f->road_face;
  size_t changed = 0;
  int label = 0;
  for (auto _ : state) {
    op.label = label++ % 2;  // alternate so that every apply changes the whole component
    changed = session.Apply(op);
  }
  state.counters["faces"] = static_cast<double>(changed);
  fs::remove_all(scratch);
}

BENCHMARK(BM_Topology)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_ViewFaceBuffer)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Lasso)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_LassoThrough)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Brush)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BrushThrough)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Fill)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PlaneGrow)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SessionFill)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
}  // namespace semap
