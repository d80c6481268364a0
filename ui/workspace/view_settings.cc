#include "ui/workspace/view_settings.h"

#include <QSettings>
#include <algorithm>

namespace semap::ui {

namespace {

QString OneOf(const QSettings& settings, const char* key, const QStringList& allowed,
              const QString& fallback) {
  const QString value = settings.value(key, fallback).toString();
  return allowed.contains(value) ? value : fallback;
}

}  // namespace

ViewSettings ViewSettings::Load(QSettings& settings) {
  ViewSettings s;
  bool ok = false;
  s.show_mesh = settings.value("layers/mesh", s.show_mesh).toBool();
  s.show_trajectory = settings.value("layers/trajectory", s.show_trajectory).toBool();
  s.show_frustums = settings.value("layers/frustums", s.show_frustums).toBool();
  s.show_ground_map = settings.value("layers/ground_map", s.show_ground_map).toBool();
  s.show_points = settings.value("layers/points", s.show_points).toBool();
  const int level = settings.value("layers/octree_level", s.octree_level).toInt(&ok);
  if (ok && level >= 1 && level <= 16) s.octree_level = level;
  s.octree_free = settings.value("layers/octree_free", s.octree_free).toBool();
  s.octree_coloring =
      OneOf(settings, "layers/octree_coloring", {"label", "confidence"}, s.octree_coloring);
  s.mesh_coloring = OneOf(settings, "layers/mesh_coloring",
                          {"label", "rgb", "height", "confidence"}, s.mesh_coloring);
  s.image_side = OneOf(settings, "image/side", {"left", "right"}, s.image_side);
  s.overlay = OneOf(settings, "image/overlay", {"none", "labels", "depth"}, s.overlay);
  s.overlay_source = OneOf(settings, "image/source", {"gt", "pred"}, s.overlay_source);
  const double opacity = settings.value("image/opacity", s.overlay_opacity).toDouble(&ok);
  if (ok && opacity >= 0 && opacity <= 1) s.overlay_opacity = opacity;
  s.side_by_side = settings.value("image/side_by_side", s.side_by_side).toBool();
  s.recent_projects = settings.value("recent").toStringList().mid(0, kMaxRecent);
  s.window_geometry = settings.value("window/geometry").toByteArray();
  s.window_state = settings.value("window/state").toByteArray();
  return s;
}

void ViewSettings::Save(QSettings& settings) const {
  settings.setValue("layers/mesh", show_mesh);
  settings.setValue("layers/trajectory", show_trajectory);
  settings.setValue("layers/frustums", show_frustums);
  settings.setValue("layers/ground_map", show_ground_map);
  settings.setValue("layers/points", show_points);
  settings.setValue("layers/octree_level", octree_level);
  settings.setValue("layers/octree_free", octree_free);
  settings.setValue("layers/octree_coloring", octree_coloring);
  settings.setValue("layers/mesh_coloring", mesh_coloring);
  settings.setValue("image/side", image_side);
  settings.setValue("image/overlay", overlay);
  settings.setValue("image/source", overlay_source);
  settings.setValue("image/opacity", overlay_opacity);
  settings.setValue("image/side_by_side", side_by_side);
  settings.setValue("recent", recent_projects);
  settings.setValue("window/geometry", window_geometry);
  settings.setValue("window/state", window_state);
  settings.sync();
}

ViewState ViewSettings::ToViewState() const {
  ViewState view;
  view.set_visible(SceneLayer::kMesh, show_mesh);
  view.set_visible(SceneLayer::kTrajectory, show_trajectory);
  view.set_visible(SceneLayer::kFrustums, show_frustums);
  view.set_visible(SceneLayer::kOctree, false);  // shown on request: see the header
  view.set_visible(SceneLayer::kGroundMap, show_ground_map);
  view.set_visible(SceneLayer::kPoints, show_points);
  view.octree.max_level = octree_level;
  view.octree.show_free = octree_free;
  view.octree_by_confidence = octree_coloring == "confidence";
  view.coloring = ParseMeshColoring(mesh_coloring.toStdString());
  // Load() kept only known names; the defaults stand for anything else.
  view.image.side = kImageSideNames.Find(image_side.toStdString()).value_or(view.image.side);
  view.image.overlay = kImageOverlayNames.Find(overlay.toStdString()).value_or(view.image.overlay);
  view.image.source =
      kOverlaySourceNames.Find(overlay_source.toStdString()).value_or(view.image.source);
  view.image.opacity = overlay_opacity;
  view.image.side_by_side = side_by_side;
  return view;
}

void ViewSettings::FromViewState(const ViewState& view) {
  show_mesh = view.visible(SceneLayer::kMesh);
  show_trajectory = view.visible(SceneLayer::kTrajectory);
  show_frustums = view.visible(SceneLayer::kFrustums);
  show_ground_map = view.visible(SceneLayer::kGroundMap);
  show_points = view.visible(SceneLayer::kPoints);
  octree_level = view.octree.max_level;
  octree_free = view.octree.show_free;
  octree_coloring = view.octree_by_confidence ? "confidence" : "label";
  mesh_coloring = MeshColoringName(view.coloring);
  image_side = kImageSideNames.Name(view.image.side);
  overlay = kImageOverlayNames.Name(view.image.overlay);
  overlay_source = kOverlaySourceNames.Name(view.image.source);
  overlay_opacity = view.image.opacity;
  side_by_side = view.image.side_by_side;
}

namespace {

// One settings key per source: its path with the separators QSettings treats as groups
// replaced.
QString BookmarkKey(const QString& source) {
  QString key = source;
  key.replace('/', '|').replace('\\', '|');
  return "bookmarks/" + key;
}

}  // namespace

std::vector<ViewCamera> ViewSettings::LoadBookmarks(QSettings& settings, const QString& source) {
  std::vector<ViewCamera> cameras;
  for (const QString& text : settings.value(BookmarkKey(source)).toStringList()) {
    try {
      cameras.push_back(ViewCameraFromJson(text.toStdString(), "a bookmark"));
    } catch (const std::exception&) {
      // A malformed entry is dropped: settings must never stop the viewer.
    }
  }
  if (cameras.size() > kMaxBookmarks) cameras.erase(cameras.begin(), cameras.end() - kMaxBookmarks);
  return cameras;
}

void ViewSettings::SaveBookmarks(QSettings& settings, const QString& source,
                                 const std::vector<ViewCamera>& cameras) {
  QStringList texts;
  const size_t first = cameras.size() > kMaxBookmarks ? cameras.size() - kMaxBookmarks : 0;
  for (size_t i = first; i < cameras.size(); ++i) {
    texts << QString::fromStdString(ViewCameraToJson(cameras[i]));
  }
  settings.setValue(BookmarkKey(source), texts);
  settings.sync();
}

void ViewSettings::AddRecent(const QString& path) {
  recent_projects.removeAll(path);
  recent_projects.prepend(path);
  while (recent_projects.size() > kMaxRecent) recent_projects.removeLast();
}

}  // namespace semap::ui
