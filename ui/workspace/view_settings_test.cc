#include "ui/workspace/view_settings.h"

#include <gtest/gtest.h>

#include <QSettings>

#include "testing.h"

namespace semap::ui {
namespace {

QString IniPath(const semap::testing::ScratchDir& dir) {
  return QString::fromStdString((dir / "viewer.ini").string());
}

TEST(ViewSettingsTest, RoundTripsThroughQSettings) {
  semap::testing::ScratchDir dir;
  ViewSettings s;
  s.show_mesh = false;
  s.show_frustums = false;
  s.octree_level = 12;
  s.octree_free = true;
  s.octree_coloring = "confidence";  // issue 23 B9: it was not saved
  s.mesh_coloring = "confidence";
  s.show_ground_map = false;
  s.image_side = "right";
  s.overlay = "depth";
  s.overlay_source = "pred";
  s.overlay_opacity = 0.8;
  s.side_by_side = true;
  s.AddRecent("/a");
  s.window_state = QByteArray("\x01\x02", 2);
  {
    QSettings store(IniPath(dir), QSettings::IniFormat);
    s.Save(store);
  }
  QSettings store(IniPath(dir), QSettings::IniFormat);
  const ViewSettings read = ViewSettings::Load(store);
  EXPECT_FALSE(read.show_mesh);
  EXPECT_TRUE(read.show_trajectory);
  EXPECT_FALSE(read.show_frustums);
  EXPECT_FALSE(read.show_ground_map);
  EXPECT_EQ(read.octree_level, 12);
  EXPECT_TRUE(read.octree_free);
  EXPECT_EQ(read.octree_coloring, "confidence");
  EXPECT_TRUE(read.ToViewState().octree_by_confidence);
  EXPECT_EQ(read.mesh_coloring, "confidence");
  EXPECT_EQ(read.image_side, "right");
  EXPECT_EQ(read.overlay, "depth");
  EXPECT_EQ(read.overlay_source, "pred");
  EXPECT_DOUBLE_EQ(read.overlay_opacity, 0.8);
  EXPECT_TRUE(read.side_by_side);
  EXPECT_EQ(read.recent_projects, QStringList{"/a"});
  EXPECT_EQ(read.window_state, s.window_state);
}

TEST(ViewSettingsTest, MalformedValuesKeepTheDefaults) {
  semap::testing::ScratchDir dir;
  {
    QSettings store(IniPath(dir), QSettings::IniFormat);
    store.setValue("layers/mesh_coloring", "quality");
    store.setValue("image/overlay", 3);
    store.setValue("image/opacity", 7.5);
    store.setValue("layers/octree_level", 17);
    store.setValue("layers/octree_coloring", "rainbow");
  }
  QSettings store(IniPath(dir), QSettings::IniFormat);
  const ViewSettings read = ViewSettings::Load(store);
  const ViewSettings defaults;
  EXPECT_EQ(read.mesh_coloring, defaults.mesh_coloring);
  EXPECT_EQ(read.overlay, defaults.overlay);
  EXPECT_EQ(read.overlay_opacity, defaults.overlay_opacity);
  EXPECT_EQ(read.octree_level, defaults.octree_level);
  EXPECT_EQ(read.octree_coloring, defaults.octree_coloring);
}

TEST(ViewSettingsTest, RecentProjectsAreMostRecentFirstWithoutDuplicatesAndCapped) {
  ViewSettings s;
  for (int i = 0; i < 10; ++i) s.AddRecent(QString("/p%1").arg(i));
  s.AddRecent("/p5");
  ASSERT_EQ(s.recent_projects.size(), ViewSettings::kMaxRecent);
  EXPECT_EQ(s.recent_projects.front(), "/p5");
  EXPECT_EQ(s.recent_projects.count("/p5"), 1);
  EXPECT_EQ(s.recent_projects[1], "/p9");
}

// Camera bookmarks, per project: they round-trip, keep the last nine, and a malformed entry is
// dropped rather than stopping the viewer.
TEST(ViewSettingsTest, BookmarksRoundTripPerSource) {
  semap::testing::ScratchDir dir;
  QSettings store(IniPath(dir), QSettings::IniFormat);
  std::vector<ViewCamera> cameras;
  for (int i = 0; i < 11; ++i) {
    ViewCamera c;
    c.position = {double(i), -10, -20};
    cameras.push_back(c);
  }
  ViewSettings::SaveBookmarks(store, "/data/a", cameras);
  ViewSettings::SaveBookmarks(store, "/data/b", {cameras[0]});
  const std::vector<ViewCamera> a = ViewSettings::LoadBookmarks(store, "/data/a");
  ASSERT_EQ(a.size(), 9u);
  EXPECT_EQ(a.front().position.x(), 2);
  EXPECT_EQ(a.back().position.x(), 10);
  EXPECT_EQ(ViewSettings::LoadBookmarks(store, "/data/b").size(), 1u);
  EXPECT_TRUE(ViewSettings::LoadBookmarks(store, "/data/c").empty());
  store.setValue("bookmarks/|data|b", QStringList{"{not json", ""});
  EXPECT_TRUE(ViewSettings::LoadBookmarks(store, "/data/b").empty());
}

}  // namespace
}  // namespace semap::ui
