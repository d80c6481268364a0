#include "ui/render_command.h"

#include <cmath>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/image_io.h"
#include "ui/offscreen_window.h"
#include "ui/scene_setup.h"
#include "ui/workspace/workspace.h"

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

void RenderImageView(Workspace& workspace, const RenderRequest& request) {
  const SceneModel& model = workspace.model();
  if (!model.dataset()) throw Error(model.source(), "has no readable dataset: no images to show");
  ViewState view = workspace.view();
  view.image.overlay = kImageOverlayNames.Parse(request.overlay, "--overlay");
  view.image.source = kOverlaySourceNames.Parse(request.source, "--source");
  view.image.opacity = request.opacity;
  view.image.side_by_side = request.side_by_side;
  workspace.SetView(view);
  const auto render = [&](int frame) {
    CheckFrame(model, frame, model.num_frames(), "frames");
    workspace.SetFrame(frame);
    if (workspace.frame() == nullptr) throw Error(workspace.frame_error());
    return workspace.ComposedFrame();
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
// one frame's camera, or else `overview`; `show_frame` draws what belongs to the shot's frame.
void WriteShots(const SceneModel& model, const RenderRequest& request, SceneRenderer& scene,
                const std::function<void(int)>& show_frame,
                const std::function<ViewCamera(int)>& camera_of,
                const std::function<ViewCamera()>& overview) {
  const int frames = static_cast<int>(model.trajectory().size());
  OffscreenWindow window(scene, {request.width, request.height});
  if (request.camera_path) {
    for (int frame : CameraPathFrames(frames, request.step)) {
      show_frame(frame);
      Write(SequencePath(request.out, frame), window.Render(camera_of(frame)));
    }
  } else if (request.camera_file) {
    if (request.frame) show_frame(*request.frame);
    Write(request.out, window.Render(ReadViewCamera(*request.camera_file)));
  } else if (request.frame) {
    CheckFrame(model, *request.frame, frames, "trajectory");
    show_frame(*request.frame);
    Write(request.out, window.Render(camera_of(*request.frame)));
  } else {
    Write(request.out, window.Render(overview()));
  }
}

// The mesh view (mesh, ground map, trajectory, frustums) or the octree view (voxels,
// trajectory, frustums).
void RenderSceneView(Workspace& workspace, const RenderRequest& request) {
  const SceneModel& model = workspace.model();
  ViewState view = workspace.view();
  const bool octree = request.view == "octree";
  view.set_visible(SceneLayer::kMesh, !octree);
  view.set_visible(SceneLayer::kGroundMap, !octree);
  view.set_visible(SceneLayer::kOctree, octree);
  if (octree) {
    if (!model.octree_file()) {
      throw Error(model.source(), "has no octree output yet (no \"octree\" stage in the manifest)");
    }
    if (request.coloring != "label" && request.coloring != "confidence") {
      throw Error("--color for the octree view must be label or confidence");
    }
    view.octree.max_level = request.octree_level;
    view.octree.show_free = request.show_free;
    view.octree_by_confidence = request.coloring == "confidence";
  } else {
    view.mesh = request.mesh;
    view.coloring = ParseMeshColoring(request.coloring);
  }
  workspace.SetView(view);
  if (octree) {
    std::printf("octree: %zu cells at level %d\n", workspace.voxels().centres.size(),
                workspace.voxels().level);
  } else if (const auto mesh = workspace.mesh(); mesh && mesh->unavailable) {
    std::printf("mesh %s has no %s colours; coloured by %s\n", mesh->name.c_str(),
                MeshColoringName(*mesh->unavailable), MeshColoringName(mesh->coloring));
  }
  SceneRenderer scene;
  ShowLayerVisibility(workspace, scene);
  if (octree) {
    ShowVoxels(workspace, scene);
  } else {
    ShowMesh(workspace, scene);
    ShowGroundMap(workspace, scene);  // the ground beyond the mesh, as the 3D view shows it
  }
  ShowTrajectory(workspace, scene);
  ShowScan(workspace, scene);  // the first frame's, unless a shot is of another
  if (!scene.HasLayer(SceneLayer::kMesh) && !scene.HasLayer(SceneLayer::kOctree) &&
      !scene.HasLayer(SceneLayer::kTrajectory)) {
    throw Error(model.source(), "has nothing to render in the " + request.view + " view");
  }
  const auto& poses = model.trajectory();
  WriteShots(
      model, request, scene,
      [&](int frame) {  // the frame's frustum highlighted, its LiDAR scan when it has one
        scene.HighlightFrame(frame);
        workspace.SetFrame(frame);
        ShowScan(workspace, scene);
      },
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
void RenderMapView(Workspace& workspace, const RenderRequest& request) {
  const SceneModel& model = workspace.model();
  if (workspace.ground_map() == nullptr) {
    throw Error(model.source(),
                "has no ground map yet (no \"groundmap\" stage with map.json in the manifest)");
  }
  if (request.first_person) throw Error("--first-person does not apply to the map view");
  const GroundMapLayer& layer = *workspace.ground_map();
  SceneRenderer scene;
  ShowGroundMap(workspace, scene);
  ShowTrajectory(workspace, scene);
  const auto& poses = model.trajectory();
  const MapGeoreference& grid = layer.cell_grid();
  WriteShots(
      model, request, scene, [&](int frame) { scene.HighlightFrame(frame); },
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
  kImageOverlayNames.Parse(overlay, "--overlay");
  kOverlaySourceNames.Parse(source, "--source");
  if (!(opacity >= 0 && opacity <= 1)) throw Error("--opacity must be in [0, 1]");
  if (step < 1) throw Error("--step must be at least 1");
  if (!(map_extent_m > 0)) throw Error("--extent must be positive");
}

void RunRender(const RenderRequest& request) {
  request.Check();
  Workspace workspace;
  workspace.SetSynchronous(true);
  // Only the layers the view draws are read.
  ViewState view;
  view.set_visible(SceneLayer::kMesh, request.view == "mesh");
  view.set_visible(SceneLayer::kOctree, request.view == "octree");
  workspace.SetView(view);
  workspace.Open(request.project);
  if (request.view == "image") return RenderImageView(workspace, request);
  if (request.view == "map") return RenderMapView(workspace, request);
  RenderSceneView(workspace, request);
}

}  // namespace semap::ui
