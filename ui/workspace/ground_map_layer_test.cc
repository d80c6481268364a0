#include "ui/ground_map_layer.h"

#include <gtest/gtest.h>

#include "groundmap/groundmap_sequence.h"
#include "io/atomic_file.h"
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

TEST_F(GroundMapLayerTest, FindsEveryCellWhereTheMapStagePutIt) {
  Write(1'000'000, 1024);
  const GroundMapLayer layer = GroundMapLayer::Load(dir_.path(), {});
  // The box spans cells x -3..6, z 2..20.
  EXPECT_EQ(layer.cell_grid().width, 10);
  EXPECT_EQ(layer.cell_grid().height, 19);
  EXPECT_EQ(layer.colors().size(), cv::Size(10, 19));
  const struct {
    int cx, cz, label;
    double confidence;
  } expected[] = {{-3, 2, 0, 250}, {-3, 3, 4, 128}, {5, 20, 5, 200}, {6, 20, 0, 255}};
  for (const auto& e : expected) {
    // Anywhere inside the cell, not only its centre.
    for (const double fx : {0.05, 0.5, 0.95}) {
      const auto cell = layer.CellAt((e.cx + fx) * kCell, (e.cz + 1 - fx) * kCell);
      ASSERT_TRUE(cell) << e.cx << " " << e.cz;
      EXPECT_EQ(cell->label, e.label);
      ASSERT_TRUE(cell->confidence);
      EXPECT_NEAR(*cell->confidence, e.confidence / 255.0, 1e-12);
      EXPECT_NEAR(cell->centre_xz.x(), (e.cx + 0.5) * kCell, 1e-9);
      EXPECT_NEAR(cell->centre_xz.y(), (e.cz + 0.5) * kCell, 1e-9);
      // The colour raster shares the grid: the class's colour, opaque.
      const cv::Vec4b bgra = layer.colors().at<cv::Vec4b>(cell->pixel.y(), cell->pixel.x());
      const Rgb rgb = labels_.at(e.label).color;
      EXPECT_EQ(bgra, cv::Vec4b(rgb[2], rgb[1], rgb[0], 255));
    }
  }
  const auto empty = layer.CellAt(0.25, 5.25);  // inside the box, never observed
  ASSERT_TRUE(empty);
  EXPECT_EQ(empty->label, GroundMapLayer::kUnobserved);
  EXPECT_FALSE(empty->confidence);
  EXPECT_EQ(layer.colors().at<cv::Vec4b>(empty->pixel.y(), empty->pixel.x())[3], 0);
  EXPECT_FALSE(layer.CellAt(-1.6, 1.25));  // west of the box
  EXPECT_FALSE(layer.CellAt(0, 10.6));     // north of it
  EXPECT_EQ(DescribeMapCell(*layer.CellAt(-1.25, 1.25), labels_),
            "map cell (0, 18) at x -1.25, z 1.25: class road, confidence 0.98");
}

TEST_F(GroundMapLayerTest, LargeMapsShowTheOverviewAndPickFromIt) {
  Write(0, 5);  // no full-resolution images; overview of 10 x 19 cells at factor 4
  const GroundMapLayer layer = GroundMapLayer::Load(dir_.path(), {});
  EXPECT_EQ(layer.color_grid().pixel_m, 4 * kCell);
  EXPECT_EQ(layer.colors().size(), cv::Size(3, 5));
  EXPECT_FALSE(layer.has_confidence());
  // The block of cell (5, 20) holds it and cell (6, 20): its overview pixel is tree, the first.
  const auto cell = layer.CellAt(5.25 * kCell, 20.25 * kCell);
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->label, 5);
  EXPECT_FALSE(cell->confidence);
}

TEST_F(GroundMapLayerTest, WorldFileAndMapJsonDescribeTheSameGrid) {
  Write(1'000'000, 1024);
  const GroundMapLayer layer = GroundMapLayer::Load(dir_.path(), {});
  const MapGeoreference w = ReadWorldFile(dir_ / "map.pgw", 10, 19);
  EXPECT_NEAR(w.origin_x, layer.cell_grid().origin_x, 1e-9);
  EXPECT_NEAR(w.origin_z, layer.cell_grid().origin_z, 1e-9);
  EXPECT_NEAR(w.pixel_m, kCell, 1e-12);
  // A world file moved by a cell is refused, naming it.
  WriteTextFileAtomically(dir_ / "map.pgw", "0.5\n0\n0\n-0.5\n-1.75\n10.25\n");
  EXPECT_NE(ErrorOf([&] { GroundMapLayer::Load(dir_.path(), {}); }).find("map.pgw"),
            std::string::npos);
  WriteTextFileAtomically(dir_ / "map.pgw", "0.5\n0.1\n0\n-0.5\n-1.25\n10.25\n");
  EXPECT_NE(ErrorOf([&] { GroundMapLayer::Load(dir_.path(), {}); }).find("rotated"),
            std::string::npos);
}

TEST_F(GroundMapLayerTest, RefusesOtherFormatsAndMismatchedImages) {
  EXPECT_NE(ErrorOf([&] { GroundMapLayer::Load(dir_.path(), {}); }).find("map.json"),
            std::string::npos);
  Write(1'000'000, 1024);
  WriteTextFileAtomically(dir_ / "map.json", R"({"format": "semap-groundmap", "version": 2})");
  EXPECT_NE(ErrorOf([&] { GroundMapLayer::Load(dir_.path(), {}); }).find("version 2"),
            std::string::npos);
  Write(1'000'000, 1024);
  WriteImage(dir_ / "map_labels.png", cv::Mat(3, 3, CV_8UC1, cv::Scalar(0)));
  EXPECT_NE(ErrorOf([&] { GroundMapLayer::Load(dir_.path(), {}); }).find("10x19"),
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
