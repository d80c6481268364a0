#include "ui/render_command.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "io/ply.h"
#include "octree/semantic_octree.h"
#include "ui/ground_map_layer.h"
#include "ui/image_compose.h"
#include "ui/offscreen_window.h"
#include "ui/scene_model.h"
#include "ui/scene_setup.h"

namespace semap::ui {
namespace fs = std::filesystem;

namespace {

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

// The shots a request asks for: a flythrough (`camera_of` every step-th frame), a camera file,
// one frame's camera, or else `overview`; the frame's frustum highlighted.
void WriteShots(const SceneModel& model, const RenderRequest& request, SceneRenderer& scene,
                const std::function<ViewCamera(int)>& camera_of,
                const std::function<ViewCamera()>& overview) {
  const int frames = static_cast<int>(model.trajectory().size());
  OffscreenWindow window(scene, {request.width, request.height});
  if (request.camera_path) {
    for (int frame : CameraPathFrames(frames, request.step)) {
      scene.HighlightFrame(frame);
      Write(SequencePath(request.out, frame), window.Render(camera_of(frame)));
    }
  } else if (request.camera_file) {
    if (request.frame) scene.HighlightFrame(*request.frame);
    Write(request.out, window.Render(ReadViewCamera(*request.camera_file)));
  } else if (request.frame) {
    CheckFrame(model, *request.frame, frames, "trajectory");
    scene.HighlightFrame(*request.frame);
    Write(request.out, window.Render(camera_of(*request.frame)));
  } else {
    Write(request.out, window.Render(overview()));
  }
}

// The mesh view (mesh, ground map, trajectory, frustums) or the octree view (voxels,
// trajectory, frustums).
void RenderSceneView(const SceneModel& model, const RenderRequest& request) {
  SceneRenderer scene;
  std::optional<GroundMapLayer> map;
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
      const MeshColoring used = BestColoring(mesh, requested, mesh.face_quality);
      if (used != requested) {
        std::printf("mesh %s has no %s colours; coloured by %s\n",
                    model.meshes()[*index].name.c_str(), MeshColoringName(requested),
                    MeshColoringName(used));
      }
      scene.SetMesh(mesh, ColorMesh(mesh, used, model.labels(), mesh.face_quality));
    }
    // The ground beyond the mesh, as the viewer's 3D view shows it.
    if (model.map_file()) {
      map.emplace(GroundMapLayer::Load(model.map_file()->parent_path(), model.trajectory()));
      scene.SetGroundMap(&*map);
    }
  }
  ShowTrajectory(model, scene);
  if (!scene.HasLayer(SceneLayer::kMesh) && !scene.HasLayer(SceneLayer::kOctree) &&
      !scene.HasLayer(SceneLayer::kTrajectory)) {
    throw Error(model.source(), "has nothing to render in the " + request.view + " view");
  }
  const auto& poses = model.trajectory();
  WriteShots(
      model, request, scene,
      [&](int frame) {
        if (request.first_person) {
          PinholeCamera k;
          if (model.dataset()) k = model.dataset()->rig().left;
          if (k.fy <= 0) throw Error(model.source(), "has no intrinsics for --first-person");
          return FirstPersonCamera(poses[frame], k);
        }
        return ChaseCamera(poses[frame]);
      },
      [&] {
        scene.ResetCamera();
        return scene.GetCamera();
      });
}

// The ground map from straight above, orthographic, with the trajectory and the cameras: the
// whole map, or `map_extent_m` around a frame's camera.
void RenderMapView(const SceneModel& model, const RenderRequest& request) {
  if (!model.map_file()) {
    throw Error(model.source(),
                "has no ground map yet (no \"groundmap\" stage with map.json in the manifest)");
  }
  if (request.first_person) throw Error("--first-person does not apply to the map view");
  const GroundMapLayer layer =
      GroundMapLayer::Load(model.map_file()->parent_path(), model.trajectory());
  SceneRenderer scene;
  scene.SetGroundMap(&layer);
  ShowTrajectory(model, scene);
  const auto& poses = model.trajectory();
  const MapGeoreference& grid = layer.cell_grid();
  WriteShots(
      model, request, scene,
      [&](int frame) {
        const Vec3 c = poses[frame].translation();
        return TopDownCamera(c.x(), c.z(), layer.ground().GroundY(c.x(), c.z()),
                             request.map_extent_m / 2);
      },
      [&] {
        const double w = grid.width * grid.pixel_m, h = grid.height * grid.pixel_m;
        const double x = grid.origin_x + w / 2, z = grid.origin_z - h / 2;
        const double aspect = static_cast<double>(request.width) / request.height;
        return TopDownCamera(x, z, layer.ground().GroundY(x, z), 0.52 * std::max(h, w / aspect));
      });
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
  if (!(map_extent_m > 0)) throw Error("--extent must be positive");
}

void RunRender(const RenderRequest& request) {
  request.Check();
  const SceneModel model = SceneModel::Open(request.project);
  if (request.view == "image") return RenderImageView(model, request);
  if (request.view == "map") return RenderMapView(model, request);
  RenderSceneView(model, request);
}

}  // namespace semap::ui
