#pragma once
// What the viewer remembers between sessions (QSettings, organisation "semap", application
// "viewer"): layers, colouring, image view, window layout and recent projects. The octree layer
// is not remembered: it starts hidden (key 4 shows it), so the first screen is the mesh and a
// project opens without reading its octree.

#include <QByteArray>
#include <QString>
#include <QStringList>
#include <vector>

#include "ui/workspace/view_camera.h"
#include "ui/workspace/view_state.h"

class QSettings;

namespace semap::ui {

struct ViewSettings {
  bool show_mesh = true;
  bool show_trajectory = true;
  bool show_frustums = true;
  bool show_ground_map = true;
  bool show_points = true;            ///< the current frame's LiDAR scan, where the dataset has one
  int octree_level = 16;              ///< finest octree level drawn, 1..16
  bool octree_free = false;           ///< draw free space
  QString octree_coloring = "label";  ///< label | confidence
  QString mesh_coloring = "label";    ///< label | rgb | height | confidence (MeshColoring names)
  QString image_side = "left";        ///< left | right
  QString overlay = "labels";         ///< none | labels | depth
  QString overlay_source = "gt";      ///< gt | pred
  double overlay_opacity = 0.5;
  bool side_by_side = false;
  QStringList recent_projects;  ///< most recent first
  QByteArray window_geometry, window_state;

  static constexpr int kMaxRecent = 8;

  /// Missing or malformed values keep their defaults (a bad settings file must not stop the
  /// viewer from starting).
  static ViewSettings Load(QSettings& settings);
  void Save(QSettings& settings) const;
  /// Moves `path` to the front of recent_projects, without duplicates, at most kMaxRecent.
  void AddRecent(const QString& path);

  /// Camera bookmarks of the project or dataset at `source` (View > Bookmarks), most recent
  /// last; unreadable entries are dropped.
  static std::vector<ViewCamera> LoadBookmarks(QSettings& settings, const QString& source);
  static void SaveBookmarks(QSettings& settings, const QString& source,
                            const std::vector<ViewCamera>& cameras);
  static constexpr int kMaxBookmarks = 9;

  /// The workspace's view these settings describe, and back.
  ViewState ToViewState() const;
  void FromViewState(const ViewState& view);
};

}  // namespace semap::ui
