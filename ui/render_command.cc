#include "ui/render_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "io/ply.h"
#include "octree/semantic_octree.h"
#include "ui/image_compose.h"
#include "ui/offscreen_window.h"
#include "ui/scene_model.h"
#include "ui/scene_setup.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

void Write(const fs::path& path, const cv::Mat& image) {
  WriteImage(path, image);
  std::printf("%s\n", path.string().c_str());
}

fs::path SequencePath(const fs::path& dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  return dir / name;
}

void CheckFrame(const SceneModel& model, int frame, int count, const char* what) {
  if (frame < 0 || frame >= count) {
    throw Error(model.source(), "frame " + std::to_string(frame) + " is outside its " + what +
                                    " (0.." + std::to_string(count - 1) + ")");
  }
}

void RenderImageView(const SceneModel& model, const RenderRequest& request) {
  if (!model.dataset()) throw Error(model.source(), "has no readable dataset: no images to show");
  ImageViewOptions options;
  options.overlay = request.overlay == "none"     ? ImageOverlay::kNone
                    : request.overlay == "labels" ? ImageOverlay::kLabels
                                                  : ImageOverlay::kDepth;
  options.source =
      request.source == "gt" ? OverlaySource::kGroundTruth : OverlaySource::kPrediction;
  options.opacity = request.opacity;
  options.side_by_side = request.side_by_side;
  const auto render = [&](int frame) {
    CheckFrame(model, frame, model.num_frames(), "frames");
    return ComposeImage(model.LoadFrame(frame), model.labels(), options);
  };
  if (request.camera_path) {
    for (int frame : CameraPathFrames(model.num_frames(), request.step)) {
      Write(SequencePath(request.out, frame), render(frame));
    }
  } else {
    Write(request.out, render(request.frame.value_or(0)));
  }
}

// The mesh view (mesh, trajectory, frustums) or the octree view (voxels, trajectory, frustums).
void RenderSceneView(const SceneModel& model, const RenderRequest& request) {
  SceneRenderer scene;
  if (request.view == "octree") {
    if (!model.octree_file()) {
      throw Error(model.source(), "has no octree output yet (no \"octree\" stage in the manifest)");
    }
    if (request.coloring != "label" && request.coloring != "confidence") {
      throw Error("--color for the octree view must be label or confidence");
    }
    VoxelLayerOptions options;
    options.max_level = request.octree_level;
    options.show_free = request.show_free;
    const VoxelSet voxels = CollectVoxels(SemanticOctree::Read(*model.octree_file()), options);
    scene.SetVoxels(voxels, LabelPalette(model.labels()), request.coloring == "confidence");
    std::printf("octree: %zu cells at level %d\n", voxels.centres.size(), voxels.level);
  } else {
    const MeshColoring requested = ParseMeshColoring(request.coloring);
    if (const auto index = ChooseMesh(model, request.mesh, requested)) {
      const TriangleMesh mesh = ReadPlyMesh(model.meshes()[*index].path);
      scene.SetMesh(mesh, ColorMesh(mesh, BestColoring(mesh, requested), model.labels()));
    }
  }
  ShowTrajectory(model, scene);
  if (!scene.HasLayer(SceneLayer::kMesh) && !scene.HasLayer(SceneLayer::kOctree) &&
      !scene.HasLayer(SceneLayer::kTrajectory)) {
    throw Error(model.source(), "has nothing to render in the " + request.view + " view");
  }
  const auto& poses = model.trajectory();
  const auto camera_of = [&](int frame) {
    CheckFrame(model, frame, static_cast<int>(poses.size()), "trajectory");
    if (request.first_person) {
      PinholeCamera k;
      if (model.dataset()) k = model.dataset()->rig().left;
      if (k.fy <= 0) throw Error(model.source(), "has no intrinsics for --first-person");
      return FirstPersonCamera(poses[frame], k);
    }
    return ChaseCamera(poses[frame]);
  };
  OffscreenWindow window(scene, {request.width, request.height});
  if (request.camera_path) {
    for (int frame : CameraPathFrames(static_cast<int>(poses.size()), request.step)) {
      scene.HighlightFrame(frame);
      Write(SequencePath(request.out, frame), window.Render(camera_of(frame)));
    }
    return;
  }
  if (request.camera_file) {
    if (request.frame) scene.HighlightFrame(*request.frame);
    Write(request.out, window.Render(ReadViewCamera(*request.camera_file)));
  } else if (request.frame) {
    scene.HighlightFrame(*request.frame);
    Write(request.out, window.Render(camera_of(*request.frame)));
  } else {
    scene.ResetCamera();
    Write(request.out, window.Render());
  }
}

// A rolling surface of about `faces` triangles over 200 m x 200 m, banded into road, pavement
// and grass labels: a large mesh for timing only.
TriangleMesh GridSurface(int faces) {
  const int n = std::max(2, static_cast<int>(std::sqrt(faces / 2.0)));
  TriangleMesh mesh;
  const float step = 200.0f / n;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) {
      const float x = i * step - 100, z = j * step;
      mesh.vertices.emplace_back(x, -0.5f * std::sin(x * 0.1f) * std::cos(z * 0.07f), z);
    }
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      const uint8_t label = std::abs(i - n / 2) < n / 20 ? 0 : std::abs(i - n / 2) < n / 12 ? 3 : 8;
      mesh.faces.emplace_back(a, c, b);
      mesh.faces.emplace_back(b, c, d);
      mesh.face_labels.push_back(label);
      mesh.face_labels.push_back(label);
    }
  }
  return mesh;
}

}  // namespace

void RenderRequest::Check() const {
  if (view != "mesh" && view != "octree" && view != "map" && view != "image") {
    throw Error("--view must be mesh, octree, map or image, got \"" + view + "\"");
  }
  if (frame && camera_file) throw Error("give --frame or --camera, not both");
  if (camera_path && (frame || camera_file)) {
    throw Error("--camera-path follows the trajectory: give neither --frame nor --camera");
  }
  if (overlay != "none" && overlay != "labels" && overlay != "depth") {
    throw Error("--overlay must be none, labels or depth, got \"" + overlay + "\"");
  }
  if (source != "gt" && source != "pred") {
    throw Error("--source must be gt or pred, got \"" + source + "\"");
  }
  if (!(opacity >= 0 && opacity <= 1)) throw Error("--opacity must be in [0, 1]");
  if (step < 1) throw Error("--step must be at least 1");
}

void RunRender(const RenderRequest& request) {
  request.Check();
  const SceneModel model = SceneModel::Open(request.project);
  if (request.view == "image") return RenderImageView(model, request);
  if (request.view == "mesh" || request.view == "octree") return RenderSceneView(model, request);
  if (!model.map_file()) {
    throw Error(model.source(), "has no overhead map yet (no \"map\" stage in the manifest)");
  }
  throw Error(*model.map_file(), "the map view cannot read this stage's output format yet");
}

void RunBenchView(const fs::path& mesh_ply, int faces, int frames, int width, int height) {
  const Clock::time_point start = Clock::now();
  const TriangleMesh mesh = mesh_ply.empty() ? GridSurface(faces) : ReadPlyMesh(mesh_ply);
  const double read_s = Seconds(start);
  const Clock::time_point open_start = Clock::now();
  SceneRenderer scene;
  scene.SetMesh(
      mesh, ColorMesh(mesh, BestColoring(mesh, MeshColoring::kLabel), LabelSet::Load("road13")));
  scene.ResetCamera();
  OffscreenWindow window(scene, {width, height});
  window.Render();  // the first frame uploads the mesh to the GPU
  const double open_s = Seconds(open_start);
  const ViewCamera base = scene.GetCamera();
  const Clock::time_point render_start = Clock::now();
  for (int i = 0; i < frames; ++i) {
    // Orbit the focal point so that every frame really redraws.
    ViewCamera camera = base;
    const double angle = 2 * M_PI * (i + 1) / frames;
    const Vec3 offset = base.position - base.focal_point;
    camera.position = base.focal_point +
                      Vec3(offset.x() * std::cos(angle) - offset.z() * std::sin(angle), offset.y(),
                           offset.x() * std::sin(angle) + offset.z() * std::cos(angle));
    window.Render(camera);
  }
  const double per_frame_s = Seconds(render_start) / std::max(1, frames);
  const nlohmann::json result = {{"mesh", mesh_ply.empty() ? "generated grid" : mesh_ply.string()},
                                 {"faces", mesh.num_faces()},
                                 {"vertices", mesh.num_vertices()},
                                 {"size", std::to_string(width) + "x" + std::to_string(height)},
                                 {"read_s", read_s},
                                 {"scene_and_first_frame_s", open_s},
                                 {"open_total_s", read_s + open_s},
                                 {"frames", frames},
                                 {"render_ms_per_frame", 1000 * per_frame_s}};
  std::printf("%s\n", result.dump(2).c_str());
}

}  // namespace semap::ui
