#include "ui/scene_renderer.h"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellPicker.h>
#include <vtkFloatArray.h>
#include <vtkGlyph3DMapper.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "core/error.h"
#include "ui/ground_map_actor.h"
#include "ui/workspace/mesh_lod.h"

namespace semap::ui {

namespace {

vtkSmartPointer<vtkUnsignedCharArray> ColorArray(const std::vector<Rgb>& colors) {
  auto array = vtkSmartPointer<vtkUnsignedCharArray>::New();
  array->SetName("colors");
  array->SetNumberOfComponents(3);
  array->SetNumberOfTuples(static_cast<vtkIdType>(colors.size()));
  if (!colors.empty()) std::memcpy(array->GetPointer(0), colors.data(), colors.size() * 3);
  return array;
}

// Bulk copies instead of per-element inserts: a 1M-face mesh must open in well under 3 s.
vtkSmartPointer<vtkPolyData> MeshPolyData(const TriangleMesh& mesh) {
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(mesh.num_vertices()));
  std::memcpy(coords->GetPointer(0), mesh.vertices.data(), mesh.num_vertices() * 3 * sizeof(float));
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  offsets->SetNumberOfTuples(static_cast<vtkIdType>(mesh.num_faces() + 1));
  connectivity->SetNumberOfTuples(static_cast<vtkIdType>(mesh.num_faces() * 3));
  vtkIdType* offset = offsets->GetPointer(0);
  vtkIdType* conn = connectivity->GetPointer(0);
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    offset[f] = static_cast<vtkIdType>(3 * f);
    for (int c = 0; c < 3; ++c) conn[3 * f + c] = mesh.faces[f][c];
  }
  offset[mesh.num_faces()] = static_cast<vtkIdType>(3 * mesh.num_faces());
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  return poly;
}

// A mapper drawing `poly` with its colours (cell or point scalars) as they are.
vtkSmartPointer<vtkPolyDataMapper> ColorMapper(vtkPolyData* poly, const MeshColors& colors) {
  poly->GetCellData()->SetScalars(nullptr);
  poly->GetPointData()->SetScalars(nullptr);
  if (colors.per_face) {
    poly->GetCellData()->SetScalars(ColorArray(colors.colors));
  } else {
    poly->GetPointData()->SetScalars(ColorArray(colors.colors));
  }
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly);
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  if (colors.per_face) {
    mapper->SetScalarModeToUseCellData();
  } else {
    mapper->SetScalarModeToUsePointData();
  }
  poly->Modified();
  return mapper;
}

// The 5 corners (apex, then the far rectangle) of a camera's viewing pyramid.
std::array<Vec3, 5> FrustumCorners(const Pose& world_from_cam, const PinholeCamera& k,
                                   double depth_m) {
  const double w = k.width > 0 ? k.width : 1, h = k.height > 0 ? k.height : 1;
  const double fx = k.fx > 0 ? k.fx : w, fy = k.fy > 0 ? k.fy : w;
  const double cx = k.fx > 0 ? k.cx : w / 2, cy = k.fy > 0 ? k.cy : h / 2;
  std::array<Vec3, 5> corners;
  corners[0] = world_from_cam.translation();
  const double us[4] = {0, w, w, 0}, vs[4] = {0, 0, h, h};
  for (int i = 0; i < 4; ++i) {
    corners[i + 1] =
        world_from_cam * Vec3((us[i] - cx) / fx * depth_m, (vs[i] - cy) / fy * depth_m, depth_m);
  }
  return corners;
}

// Lines of frustums, each line carrying its frame in the cell array "frame".
vtkSmartPointer<vtkPolyData> FrustumLines(const std::vector<Pose>& poses,
                                          const std::vector<int>& frames, const PinholeCamera& k,
                                          double depth_m) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkIntArray> frame_ids;
  frame_ids->SetName("frame");
  static constexpr int kEdges[8][2] = {{0, 1}, {0, 2}, {0, 3}, {0, 4},
                                       {1, 2}, {2, 3}, {3, 4}, {4, 1}};
  for (int frame : frames) {
    const auto corners = FrustumCorners(poses[frame], k, depth_m);
    const vtkIdType base = points->GetNumberOfPoints();
    for (const Vec3& c : corners) points->InsertNextPoint(c.x(), c.y(), c.z());
    for (const auto& edge : kEdges) {
      const vtkIdType ids[2] = {base + edge[0], base + edge[1]};
      lines->InsertNextCell(2, ids);
      frame_ids->InsertNextValue(frame);
    }
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->GetCellData()->AddArray(frame_ids);
  return poly;
}

vtkSmartPointer<vtkActor> LineActor(vtkPolyData* poly, double r, double g, double b, double width) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetColor(r, g, b);
  actor->GetProperty()->SetLineWidth(static_cast<float>(width));
  actor->GetProperty()->LightingOff();
  return actor;
}

// A unit cube centred at the origin, the glyph of every voxel.
vtkSmartPointer<vtkPolyData> UnitCube() {
  vtkNew<vtkPoints> points;
  for (int i = 0; i < 8; ++i)
    points->InsertNextPoint(i & 1 ? 0.5 : -0.5, i & 2 ? 0.5 : -0.5, i & 4 ? 0.5 : -0.5);
  vtkNew<vtkCellArray> quads;
  static constexpr vtkIdType kQuads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : kQuads) quads->InsertNextCell(4, q);
  auto cube = vtkSmartPointer<vtkPolyData>::New();
  cube->SetPoints(points);
  cube->SetPolys(quads);
  return cube;
}

// Cubes for the voxels with free == `free`, or nullptr when there are none.
vtkSmartPointer<vtkActor> VoxelActor(const VoxelSet& voxels, bool free,
                                     const std::vector<Rgb>& palette, bool by_confidence) {
  vtkNew<vtkPoints> points;
  vtkNew<vtkFloatArray> sizes;
  sizes->SetName("size");
  std::vector<Rgb> colors;
  for (size_t i = 0; i < voxels.centres.size(); ++i) {
    if ((voxels.free[i] != 0) != free) continue;
    const Eigen::Vector3f& c = voxels.centres[i];
    points->InsertNextPoint(c.x(), c.y(), c.z());
    sizes->InsertNextValue(voxels.sizes[i]);
    // Occupied but unlabelled (no class scores reached the leaf): light grey, not void black.
    const bool unlabelled = voxels.labels[i] == 255;
    colors.push_back(free || unlabelled ? Rgb{175, 182, 190}
                     : by_confidence    ? ConfidenceColor(voxels.confidence[i])
                                        : palette[voxels.labels[i]]);
  }
  if (colors.empty()) return nullptr;
  vtkNew<vtkPolyData> input;
  input->SetPoints(points);
  input->GetPointData()->AddArray(sizes);
  input->GetPointData()->SetScalars(ColorArray(colors));
  vtkNew<vtkGlyph3DMapper> mapper;
  mapper->SetInputData(input);
  mapper->SetSourceData(UnitCube());
  mapper->SetScaleArray("size");
  mapper->SetScaleModeToScaleByMagnitude();
  mapper->OrientOff();
  mapper->SetColorModeToDirectScalars();
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetAmbient(0.5);
  actor->GetProperty()->SetDiffuse(0.6);
  if (free) {
    actor->GetProperty()->SetOpacity(0.12);
    actor->PickableOff();  // pick what the free space lets one see
  }
  return actor;
}

}  // namespace

struct SceneRenderer::Impl {
  vtkNew<vtkRenderer> renderer;
  vtkSmartPointer<vtkPolyData> mesh;
  vtkSmartPointer<vtkActor> mesh_actor, trajectory_actor, frustum_actor, highlight_actor;
  vtkSmartPointer<vtkActor> voxel_actor, free_actor, voxel_proxy_actor, marker_actor, scan_actor;
  vtkSmartPointer<vtkBillboardTextActor3D> marker_text;
  vtkSmartPointer<vtkActor2D> overlay;
  vtkSmartPointer<vtkPolyDataMapper> mesh_mapper, proxy_mapper;
  // Kept for the proxy, built on the first interactive frame, of a mesh above kLodMinFaces.
  TriangleMesh lod_mesh;
  MeshColors lod_colors;
  bool interactive = false;
  size_t proxy_faces = 0;
  std::vector<vtkSmartPointer<vtkActor>> map_actors;
  VoxelSet voxels;
  std::vector<Rgb> voxel_palette;
  bool voxels_by_confidence = false;
  size_t proxy_cubes = 0;
  std::vector<Pose> poses;
  PinholeCamera intrinsics;
  double frustum_m = 1;
  bool visible[kNumSceneLayers] = {true, true, true, true, true, true};

  // The octree's cubes, or their proxy while interactive and there is one.
  void ShowOctree() {
    const bool shown = visible[static_cast<int>(SceneLayer::kOctree)];
    const bool proxy = interactive && voxel_proxy_actor;
    for (vtkActor* actor : {voxel_actor.Get(), free_actor.Get()}) {
      if (actor) actor->SetVisibility(shown && !proxy);
    }
    if (voxel_proxy_actor) voxel_proxy_actor->SetVisibility(shown && proxy);
  }

  void Replace(vtkSmartPointer<vtkActor>& slot, vtkSmartPointer<vtkActor> actor, SceneLayer layer) {
    if (slot) renderer->RemoveActor(slot);
    slot = std::move(actor);
    if (slot) {
      slot->SetVisibility(visible[static_cast<int>(layer)]);
      renderer->AddActor(slot);
    }
  }
};

SceneRenderer::SceneRenderer() : impl_(std::make_unique<Impl>()) {
  impl_->renderer->GradientBackgroundOn();
  impl_->renderer->SetBackground(0.10, 0.11, 0.13);
  impl_->renderer->SetBackground2(0.30, 0.33, 0.38);
}

SceneRenderer::~SceneRenderer() = default;

vtkRenderer* SceneRenderer::renderer() { return impl_->renderer; }

void SceneRenderer::SetMesh(const TriangleMesh& mesh, const MeshColors& colors) {
  if (mesh.faces.empty()) {
    impl_->Replace(impl_->mesh_actor, nullptr, SceneLayer::kMesh);
    impl_->mesh = nullptr;
    impl_->mesh_mapper = impl_->proxy_mapper = nullptr;
    impl_->lod_mesh = TriangleMesh();
    impl_->proxy_faces = 0;
    return;
  }
  impl_->mesh = MeshPolyData(mesh);
  impl_->lod_mesh = mesh.num_faces() > kLodMinFaces ? mesh : TriangleMesh();
  auto actor = vtkSmartPointer<vtkActor>::New();
  // Mostly ambient so that label colours read true at grazing angles; enough diffuse to show
  // the shape.
  actor->GetProperty()->SetAmbient(0.55);
  actor->GetProperty()->SetDiffuse(0.55);
  actor->GetProperty()->BackfaceCullingOff();
  impl_->Replace(impl_->mesh_actor, actor, SceneLayer::kMesh);
  SetMeshColors(colors);
}

void SceneRenderer::SetMeshColors(const MeshColors& colors) {
  if (!impl_->mesh) return;
  vtkPolyData* mesh = impl_->mesh;
  const size_t expected = colors.per_face ? mesh->GetNumberOfCells() : mesh->GetNumberOfPoints();
  SEMAP_CHECK(colors.colors.size() == expected) << colors.colors.size() << " vs " << expected;
  impl_->mesh_mapper = ColorMapper(mesh, colors);
  impl_->proxy_mapper = nullptr;
  impl_->proxy_faces = 0;
  if (!impl_->lod_mesh.faces.empty()) impl_->lod_colors = colors;
  impl_->mesh_actor->SetMapper(impl_->mesh_mapper);
  SetInteractive(impl_->interactive);
}

void SceneRenderer::SetInteractive(bool interactive) {
  impl_->interactive = interactive;
  if (interactive && !impl_->voxel_proxy_actor) {
    size_t occupied = 0;
    for (uint8_t f : impl_->voxels.free) occupied += f == 0;
    if (occupied > kVoxelProxyCubes) {
      const VoxelSet proxy = CoarsenVoxels(impl_->voxels, kVoxelProxyCubes);
      impl_->proxy_cubes = proxy.centres.size();
      impl_->Replace(impl_->voxel_proxy_actor,
                     VoxelActor(proxy, false, impl_->voxel_palette, impl_->voxels_by_confidence),
                     SceneLayer::kOctree);
    }
  }
  impl_->ShowOctree();
  if (!impl_->mesh_actor) return;
  if (interactive && !impl_->lod_mesh.faces.empty() && !impl_->proxy_mapper) {
    MeshProxy proxy = ClusterMesh(impl_->lod_mesh, impl_->lod_colors,
                                  LodDivisions(impl_->lod_mesh, kLodTargetFaces));
    impl_->proxy_faces = proxy.mesh.num_faces();
    impl_->proxy_mapper = ColorMapper(MeshPolyData(proxy.mesh), proxy.colors);
  }
  impl_->mesh_actor->SetMapper(interactive && impl_->proxy_mapper ? impl_->proxy_mapper
                                                                  : impl_->mesh_mapper);
}

size_t SceneRenderer::proxy_faces() const { return impl_->proxy_faces; }

void SceneRenderer::SetScan(const ScanPoints& scan) {
  if (scan.points.empty()) {
    impl_->Replace(impl_->scan_actor, nullptr, SceneLayer::kPoints);
    return;
  }
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(static_cast<vtkIdType>(scan.points.size()));
  std::memcpy(coords->GetPointer(0), scan.points.data(), scan.points.size() * 3 * sizeof(float));
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  vtkNew<vtkIdTypeArray> offsets, connectivity;
  const auto n = static_cast<vtkIdType>(scan.points.size());
  offsets->SetNumberOfTuples(n + 1);
  connectivity->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i <= n; ++i) offsets->SetValue(i, i);
  for (vtkIdType i = 0; i < n; ++i) connectivity->SetValue(i, i);
  vtkNew<vtkCellArray> verts;
  verts->SetData(offsets, connectivity);
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetVerts(verts);
  poly->GetPointData()->SetScalars(ColorArray(scan.colors));
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUsePointData();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetPointSize(2);
  actor->GetProperty()->LightingOff();
  actor->PickableOff();  // a click inspects the surface or the voxels behind the points
  impl_->Replace(impl_->scan_actor, actor, SceneLayer::kPoints);
}

void SceneRenderer::SetGroundMap(const GroundMapLayer* layer) {
  for (const auto& actor : impl_->map_actors) impl_->renderer->RemoveActor(actor);
  impl_->map_actors.clear();
  if (layer == nullptr) return;
  impl_->map_actors = GroundMapActors(*layer);
  const bool visible = impl_->visible[static_cast<int>(SceneLayer::kGroundMap)];
  for (const auto& actor : impl_->map_actors) {
    actor->SetVisibility(visible);
    impl_->renderer->AddActor(actor);
  }
}

void SceneRenderer::SetVoxels(const VoxelSet& voxels, const std::vector<Rgb>& palette,
                              bool by_confidence) {
  SEMAP_CHECK(palette.size() == 256) << palette.size();
  impl_->voxels = voxels;
  impl_->voxel_palette = palette;
  impl_->voxels_by_confidence = by_confidence;
  impl_->Replace(impl_->voxel_actor, VoxelActor(voxels, false, palette, by_confidence),
                 SceneLayer::kOctree);
  impl_->Replace(impl_->free_actor, VoxelActor(voxels, true, palette, by_confidence),
                 SceneLayer::kOctree);
  impl_->Replace(impl_->voxel_proxy_actor, nullptr, SceneLayer::kOctree);  // built on first use
  impl_->proxy_cubes = 0;
  impl_->ShowOctree();
}

size_t SceneRenderer::proxy_cubes() const { return impl_->proxy_cubes; }

void SceneRenderer::SetOverlay(const ToolPreview& preview, int view_height) {
  if (impl_->overlay) impl_->renderer->RemoveActor2D(impl_->overlay);
  impl_->overlay = nullptr;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> lines;
  const auto add = [&](const std::vector<cv::Point2d>& path, bool closed) {
    if (path.size() < 2) return;
    std::vector<vtkIdType> ids;
    for (const cv::Point2d& p : path) {
      ids.push_back(points->InsertNextPoint(p.x, view_height - 1 - p.y, 0));
    }
    if (closed) ids.push_back(ids.front());
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  };
  add(preview.path, preview.closed);
  for (const auto& [a, b] : preview.segments) add({a, b}, false);
  if (preview.cursor && preview.radius > 0) {
    std::vector<cv::Point2d> circle;
    for (int k = 0; k < 48; ++k) {
      const double a = 2 * M_PI * k / 48;
      circle.push_back(*preview.cursor + preview.radius * cv::Point2d(std::cos(a), std::sin(a)));
    }
    add(circle, true);
  }
  if (lines->GetNumberOfCells() == 0) return;
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetLines(lines);
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(data);
  impl_->overlay = vtkSmartPointer<vtkActor2D>::New();
  impl_->overlay->SetMapper(mapper);
  impl_->overlay->GetProperty()->SetColor(1.0, 0.95, 0.2);
  impl_->overlay->GetProperty()->SetLineWidth(2);
  impl_->renderer->AddActor2D(impl_->overlay);
}

void SceneRenderer::SetMarkers(const std::vector<Vec3>& markers) {
  if (impl_->marker_actor) impl_->renderer->RemoveActor(impl_->marker_actor);
  if (impl_->marker_text) impl_->renderer->RemoveActor(impl_->marker_text);
  impl_->marker_actor = nullptr;
  impl_->marker_text = nullptr;
  if (markers.empty()) return;
  vtkNew<vtkPoints> points;
  vtkNew<vtkCellArray> dots, line;
  for (const Vec3& m : markers) {
    const vtkIdType id = points->InsertNextPoint(m.x(), m.y(), m.z());
    dots->InsertNextCell(1, &id);
  }
  vtkNew<vtkPolyData> data;
  data->SetPoints(points);
  data->SetVerts(dots);
  if (markers.size() == 2) {
    const vtkIdType ends[2] = {0, 1};
    line->InsertNextCell(2, ends);
    data->SetLines(line);
  }
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(data);
  impl_->marker_actor = vtkSmartPointer<vtkActor>::New();
  impl_->marker_actor->SetMapper(mapper);
  vtkProperty* property = impl_->marker_actor->GetProperty();
  property->SetColor(0.0, 0.9, 1.0);
  property->SetPointSize(14);
  property->RenderPointsAsSpheresOn();
  property->SetLineWidth(3);
  property->SetLighting(false);
  impl_->marker_actor->PickableOff();
  impl_->renderer->AddActor(impl_->marker_actor);
  if (markers.size() == 2) {
    char text[32];
    std::snprintf(text, sizeof(text), "%.2f m", (markers[1] - markers[0]).norm());
    const Vec3 middle = 0.5 * (markers[0] + markers[1]);
    impl_->marker_text = vtkSmartPointer<vtkBillboardTextActor3D>::New();
    impl_->marker_text->SetInput(text);
    impl_->marker_text->SetPosition(middle.x(), middle.y(), middle.z());
    vtkTextProperty* style = impl_->marker_text->GetTextProperty();
    style->SetFontSize(18);
    style->SetColor(0.0, 0.9, 1.0);
    style->BoldOn();
    style->SetBackgroundColor(0.1, 0.1, 0.12);
    style->SetBackgroundOpacity(0.7);
    style->SetJustificationToCentered();
    impl_->marker_text->PickableOff();
    impl_->renderer->AddActor(impl_->marker_text);
  }
}

const VoxelSet& SceneRenderer::voxels() const { return impl_->voxels; }

void SceneRenderer::SetTrajectory(const std::vector<Pose>& world_from_cam,
                                  const PinholeCamera& intrinsics, double frustum_m,
                                  int frustum_every,
                                  const std::vector<std::pair<int, int>>& pieces) {
  impl_->poses = world_from_cam;
  impl_->intrinsics = intrinsics;
  impl_->frustum_m = frustum_m;
  if (world_from_cam.empty()) {
    impl_->Replace(impl_->trajectory_actor, nullptr, SceneLayer::kTrajectory);
    impl_->Replace(impl_->frustum_actor, nullptr, SceneLayer::kFrustums);
    HighlightFrame(-1);
    return;
  }
  vtkNew<vtkPoints> points;
  for (const Pose& pose : world_from_cam) {
    const Vec3 c = pose.translation();
    points->InsertNextPoint(c.x(), c.y(), c.z());
  }
  vtkNew<vtkCellArray> line;
  const int n = static_cast<int>(world_from_cam.size());
  for (auto [first, end] : pieces.empty() ? std::vector<std::pair<int, int>>{{0, n}} : pieces) {
    first = std::clamp(first, 0, n);
    end = std::clamp(end, first, n);
    line->InsertNextCell(static_cast<vtkIdType>(end - first));
    for (int i = first; i < end; ++i) line->InsertCellPoint(i);
  }
  vtkNew<vtkPolyData> path;
  path->SetPoints(points);
  path->SetLines(line);
  auto trajectory = LineActor(path, 1.0, 0.55, 0.1, 3);
  trajectory->PickableOff();  // it runs through every camera centre: pick the frustums there
  impl_->Replace(impl_->trajectory_actor, trajectory, SceneLayer::kTrajectory);

  std::vector<int> frames;
  for (int i = 0; i < static_cast<int>(world_from_cam.size()); i += std::max(1, frustum_every)) {
    frames.push_back(i);
  }
  impl_->Replace(
      impl_->frustum_actor,
      LineActor(FrustumLines(world_from_cam, frames, intrinsics, frustum_m), 0.85, 0.85, 0.9, 1),
      SceneLayer::kFrustums);
}

void SceneRenderer::HighlightFrame(int frame) {
  if (frame < 0 || frame >= static_cast<int>(impl_->poses.size())) {
    impl_->Replace(impl_->highlight_actor, nullptr, SceneLayer::kFrustums);
    return;
  }
  auto actor =
      LineActor(FrustumLines(impl_->poses, {frame}, impl_->intrinsics, 2.5 * impl_->frustum_m), 1.0,
                0.9, 0.1, 4);
  actor->PickableOff();
  impl_->Replace(impl_->highlight_actor, actor, SceneLayer::kFrustums);
}

void SceneRenderer::SetLayerVisible(SceneLayer layer, bool visible) {
  impl_->visible[static_cast<int>(layer)] = visible;
  const auto set = [&](vtkActor* actor) {
    if (actor) actor->SetVisibility(visible);
  };
  switch (layer) {
    case SceneLayer::kMesh:
      set(impl_->mesh_actor);
      break;
    case SceneLayer::kTrajectory:
      set(impl_->trajectory_actor);
      break;
    case SceneLayer::kFrustums:
      set(impl_->frustum_actor);
      set(impl_->highlight_actor);
      break;
    case SceneLayer::kOctree:
      impl_->ShowOctree();
      break;
    case SceneLayer::kGroundMap:
      for (const auto& actor : impl_->map_actors) set(actor);
      break;
    case SceneLayer::kPoints:
      set(impl_->scan_actor);
      break;
  }
}

bool SceneRenderer::HasLayer(SceneLayer layer) const {
  switch (layer) {
    case SceneLayer::kMesh:
      return impl_->mesh_actor != nullptr;
    case SceneLayer::kTrajectory:
    case SceneLayer::kFrustums:
      return !impl_->poses.empty();
    case SceneLayer::kOctree:
      return !impl_->voxels.centres.empty();
    case SceneLayer::kGroundMap:
      return !impl_->map_actors.empty();
    case SceneLayer::kPoints:
      return impl_->scan_actor != nullptr;
  }
  return false;
}

void SceneRenderer::SetCamera(const ViewCamera& camera) {
  vtkCamera* c = impl_->renderer->GetActiveCamera();
  c->SetPosition(camera.position.data());
  c->SetFocalPoint(camera.focal_point.data());
  c->SetViewUp(camera.view_up.data());
  c->SetViewAngle(camera.view_angle_deg);
  c->SetParallelProjection(camera.parallel_scale_m > 0);
  if (camera.parallel_scale_m > 0) c->SetParallelScale(camera.parallel_scale_m);
  impl_->renderer->ResetCameraClippingRange();
}

ViewCamera SceneRenderer::GetCamera() const {
  vtkCamera* c = impl_->renderer->GetActiveCamera();
  ViewCamera camera;
  c->GetPosition(camera.position.data());
  c->GetFocalPoint(camera.focal_point.data());
  c->GetViewUp(camera.view_up.data());
  camera.view_angle_deg = c->GetViewAngle();
  camera.parallel_scale_m = c->GetParallelProjection() ? c->GetParallelScale() : 0;
  return camera;
}

void SceneRenderer::ResetCamera() {
  double bounds[6];
  impl_->renderer->ComputeVisiblePropBounds(bounds);
  if (bounds[0] > bounds[1]) return;  // nothing visible
  if (!impl_->poses.empty()) {
    // What is shown within 25 m of the drive (a synthetic world or a long fused map is far
    // larger than what a sequence sees), and the drive itself: centred on what there is to
    // see, not on the drive (a short drive sees ahead of it).
    Eigen::AlignedBox3d drive, near;
    for (const Pose& pose : impl_->poses) drive.extend(pose.translation());
    const Vec3 margin(25, 5, 25);
    near.extend(drive.min() - margin);
    near.extend(drive.max() + margin);
    Eigen::AlignedBox3d shown(Vec3(bounds[0], bounds[2], bounds[4]),
                              Vec3(bounds[1], bounds[3], bounds[5]));
    shown = shown.intersection(near);
    if (shown.isEmpty()) shown = near;
    shown.extend(drive);
    for (int axis = 0; axis < 3; ++axis) {
      bounds[2 * axis] = shown.min()[axis];
      bounds[2 * axis + 1] = shown.max()[axis];
    }
  }
  const Vec3 centre(0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]),
                    0.5 * (bounds[4] + bounds[5]));
  // Look along the trajectory's first heading when there is one (KITTI: forward is +z), from
  // above: a road scene reads best as a three-quarter view.
  Vec3 forward(0, 0, 1);
  if (!impl_->poses.empty()) forward = impl_->poses.front().linear().col(2);
  forward.y() = 0;
  if (forward.norm() < 1e-6) forward = Vec3(0, 0, 1);
  forward.normalize();
  const Vec3 up(0, -1, 0);
  vtkCamera* c = impl_->renderer->GetActiveCamera();
  c->ParallelProjectionOff();
  const Vec3 position = centre - forward + 1.2 * up;
  c->SetFocalPoint(centre.data());
  c->SetPosition(position.data());
  c->SetViewUp(up.data());
  c->SetViewAngle(35);
  impl_->renderer->ResetCamera(bounds);
  c->Zoom(1.1);  // ResetCamera fits the bounding sphere, which leaves a wide margin
  impl_->renderer->ResetCameraClippingRange();
}

ScenePick SceneRenderer::Pick(int x, int y) {
  ScenePick pick;
  SetInteractive(false);  // face ids are the full mesh's
  // The cubes are glyphs, which VTK's picker sees only as their centre points: the ray from
  // the eye through the pixel is tested against them directly.
  vtkRenderer* r = impl_->renderer;
  const auto world_at = [r, x, y](double depth) {
    r->SetDisplayPoint(x, y, depth);
    r->DisplayToWorld();
    const double* w = r->GetWorldPoint();
    return Eigen::Vector3d(w[0] / w[3], w[1] / w[3], w[2] / w[3]);
  };
  const Eigen::Vector3d near = world_at(0), ray = world_at(1) - near;
  double voxel_t = std::numeric_limits<double>::infinity();
  const bool cubes = impl_->visible[static_cast<int>(SceneLayer::kOctree)];
  const int voxel = cubes ? FirstVoxelOnRay(impl_->voxels, near, ray, false, &voxel_t) : -1;
  vtkNew<vtkCellPicker> picker;
  picker->SetTolerance(0.005);
  const bool hit = picker->Pick(x, y, 0, impl_->renderer) != 0;
  const double hit_t =
      hit ? (Eigen::Vector3d(picker->GetPickPosition()) - near).dot(ray) / ray.squaredNorm()
          : std::numeric_limits<double>::infinity();
  if (voxel >= 0 && voxel_t <= hit_t) {
    pick.kind = ScenePick::Kind::kVoxel;
    pick.voxel = voxel;
    pick.point = near + voxel_t * ray;
    return pick;
  }
  if (!hit) return pick;
  picker->GetPickPosition(pick.point.data());
  vtkActor* actor = picker->GetActor();
  if (actor != nullptr && actor == impl_->mesh_actor.Get()) {
    pick.kind = ScenePick::Kind::kMeshFace;
    pick.face = static_cast<int>(picker->GetCellId());
  } else if (actor != nullptr && std::find(impl_->map_actors.begin(), impl_->map_actors.end(),
                                           actor) != impl_->map_actors.end()) {
    pick.kind = ScenePick::Kind::kMapCell;
  } else if (actor != nullptr && actor == impl_->frustum_actor.Get()) {
    auto* frames =
        vtkIntArray::SafeDownCast(vtkPolyData::SafeDownCast(actor->GetMapper()->GetInput())
                                      ->GetCellData()
                                      ->GetArray("frame"));
    if (frames != nullptr && picker->GetCellId() >= 0) {
      pick.kind = ScenePick::Kind::kCamera;
      pick.frame = frames->GetValue(picker->GetCellId());
    }
  }
  return pick;
}

}  // namespace semap::ui
