#include "ui/workspace/ground_map_layer.h"

#include <gtest/gtest.h>

#include <tuple>

#include "groundmap/groundmap_file.h"
#include "testing.h"

namespace semap::ui {
namespace {

using semap::testing::ErrorOf;
using semap::testing::ScratchDir;

constexpr int kTile = 16;
constexpr double kCell = 0.5;

void SetCell(GroundMapSolution& solution, std::int64_t cx, std::int64_t cz, uint8_t label,
             uint8_t confidence) {
  const auto floor_div = [](std::int64_t a) {
    return a >= 0 ? a / kTile : (a - kTile + 1) / kTile;
  };
  const TileKey key{static_cast<int>(floor_div(cx)), static_cast<int>(floor_div(cz))};
  TileLabels& tile = solution.tiles[key];
  if (tile.crf.empty()) {
    tile.crf.assign(kTile * kTile, GroundMapSolution::kUnobserved);
    tile.unary = tile.crf;
    tile.confidence.assign(kTile * kTile, 0);
  }
  const std::size_t i =
      (cx - std::int64_t{key.x} * kTile) + (cz - std::int64_t{key.z} * kTile) * kTile;
  tile.crf[i] = tile.unary[i] = label;
  tile.confidence[i] = confidence;
  ++solution.observed_cells;
}

// Cells in two tiles on either side of the world origin, written by the map stage's own writer:
// the viewer must find each cell's class where the stage put it.
class GroundMapLayerTest : public ::testing::Test {
 protected:
  GroundMapLayerTest() {
    solution_.cell_m = kCell;
    solution_.tile_cells = kTile;
    SetCell(solution_, -3, 2, 0, 250);  // road, west of the origin
    SetCell(solution_, -3, 3, 4, 128);  // pavement north of it
    SetCell(solution_, 5, 20, 5, 200);  // tree, in tile (0, 1)
    SetCell(solution_, 6, 20, 0, 255);
  }
  void Write(std::int64_t max_image_cells, int overview_side) {
    WriteGroundMap(solution_, labels_, {{"label_set", "road13"}}, max_image_cells, overview_side,
                   dir_.path());
  }

  LabelSet labels_ = LabelSet::Load("road13");
  GroundMapSolution solution_;
  ScratchDir dir_;
};

TEST_F(GroundMapLayerTest, DrawsObservedCellsOpaqueAndTheRestTransparent) {
  Write(1'000'000, 1024);
  const GroundMapLayer layer = GroundMapLayer::Load(dir_.path(), {});
  EXPECT_EQ(layer.colors().size(), cv::Size(10, 19));
  for (const auto& [cx, cz, label] : {std::tuple{-3, 2, 0}, {-3, 3, 4}, {5, 20, 5}}) {
    const auto cell = layer.CellAt((cx + 0.5) * kCell, (cz + 0.5) * kCell);
    ASSERT_TRUE(cell);
    EXPECT_EQ(cell->label, label);
    const Rgb rgb = labels_.at(label).color;
    EXPECT_EQ(layer.colors().at<cv::Vec4b>(cell->pixel.y(), cell->pixel.x()),
              cv::Vec4b(rgb[2], rgb[1], rgb[0], 255));
  }
  const auto empty = layer.CellAt(0.25, 5.25);  // inside the box, never observed
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->label, GroundMapLayer::kUnobserved);
  EXPECT_EQ(layer.colors().at<cv::Vec4b>(empty->pixel.y(), empty->pixel.x())[3], 0);
  EXPECT_EQ(DescribeMapCell(*layer.CellAt(-1.25, 1.25), labels_),
            "map cell (0, 18) at x -1.25, z 1.25: class road, confidence 0.98");
  EXPECT_NE(ErrorOf([] { GroundMapLayer::Load("/nonexistent", {}); }).find("map.json"),
            std::string::npos);
}

TEST(GroundHeightTest, GroundLiesTheCameraHeightBelowTheNearestCamera) {
  std::vector<Pose> poses;
  for (int i = 0; i < 5; ++i) {
    Pose pose = Pose::Identity();
    pose.translation() = Vec3(0, -0.5 * i, 10.0 * i);  // climbing: y points down
    poses.push_back(pose);
  }
  const GroundHeight ground(poses, 1.5);
  EXPECT_NEAR(ground.GroundY(0, 0), 1.5, 1e-12);
  EXPECT_NEAR(ground.GroundY(3, 21), -1.0 + 1.5, 1e-12);  // nearest is frame 2
  EXPECT_NEAR(ground.GroundY(-50, 400), -2.0 + 1.5, 1e-12);
  // A pitched camera's down axis is not world y: the ground follows the camera's own axis.
  Pose pitched = Pose::Identity();
  pitched.linear() = Eigen::AngleAxisd(0.1, Vec3::UnitX()).toRotationMatrix();
  EXPECT_NEAR(GroundHeight({pitched}, 2.0).GroundY(0, 0), 2.0 * std::cos(0.1), 1e-12);
  EXPECT_NEAR(GroundHeight({}, 1.65).GroundY(7, 7), 1.65, 1e-12);
}

TEST(TileRasterTest, TilesCoverTheRasterOnce) {
  const auto tiles = TileRaster(5000, 2100, 2048);
  ASSERT_EQ(tiles.size(), 6u);
  std::int64_t area = 0;
  for (const MapTile& t : tiles) {
    EXPECT_LE(t.cols, 2048);
    EXPECT_LE(t.rows, 2048);
    area += std::int64_t{t.cols} * t.rows;
  }
  EXPECT_EQ(area, 5000LL * 2100);
  EXPECT_EQ(tiles.back().col0 + tiles.back().cols, 5000);
  EXPECT_EQ(tiles.back().row0 + tiles.back().rows, 2100);
}

}  // namespace
}  // namespace semap::ui
