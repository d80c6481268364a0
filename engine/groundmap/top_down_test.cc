// The map judged from above: the world's labels rasterised straight down (the highest surface
// wins) and the scores against them, on a scene small enough to count by hand.

#include "groundmap/top_down.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "eval/mesh_metrics.h"
#include "testing.h"

namespace semap {
namespace {

// A horizontal rectangle at height `up` metres (KITTI's y points down), labelled `label`.
void AddRectangle(TriangleMesh& mesh, float x0, float x1, float z0, float z1, float up,
                  uint8_t label) {
  const int base = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(),
                       {{x0, -up, z0}, {x1, -up, z0}, {x1, -up, z1}, {x0, -up, z1}});
  mesh.faces.emplace_back(base, base + 1, base + 2);
  mesh.faces.emplace_back(base, base + 2, base + 3);
  mesh.face_labels.insert(mesh.face_labels.end(), 2, label);
}

// Road over 4 m x 4 m, a car's roof (1.5 m) over x, z in [1, 2], a tree's canopy (4 m) over
// x, z in [3, 4], and a wall seen edge-on from above; cells of 25 cm in one 16 x 16 tile.
struct Scene {
  TriangleMesh world;
  GroundMapSolution map;
  Scene() {
    AddRectangle(world, 0, 4, 0, 4, 0, 0);
    AddRectangle(world, 1, 2, 1, 2, 1.5f, 2);
    AddRectangle(world, 3, 4, 3, 4, 4, 5);
    const int base = static_cast<int>(world.vertices.size());
    world.vertices.insert(world.vertices.end(), {{0.5f, 0, 0}, {0.5f, -3, 0}, {0.5f, -3, 4}});
    world.faces.emplace_back(base, base + 1, base + 2);
    world.face_labels.push_back(1);
    map.cell_m = 0.25;
    map.tile_cells = 16;
    TileLabels& tile = map.tiles[{0, 0}];
    tile.crf.assign(256, 0);
    for (int z = 4; z < 12; ++z) {
      for (int x = 4; x < 8; ++x) tile.crf[x + 16 * z] = 2;  // the car and a streak behind it
    }
    tile.unary = tile.crf;
    tile.confidence.assign(256, 255);
    map.observed_cells = 256;
  }
};

TEST(TopDown, TheHighestSurfaceOverEachCellCentre) {
  const Scene scene;
  const TopDownTruth truth = RenderTopDown(scene.world, scene.map);
  int road = 0, vehicle = 0, tree = 0;
  for (int cz = 0; cz < 16; ++cz) {
    for (int cx = 0; cx < 16; ++cx) {
      const uint8_t label = truth.Label(cx, cz);
      road += label == 0;
      vehicle += label == 2;
      tree += label == 5;
      if (cx >= 4 && cx < 8 && cz >= 4 && cz < 8) {
        EXPECT_EQ(label, 2) << cx << " " << cz;
      }
    }
  }
  EXPECT_EQ(vehicle, 16);  // 1 m x 1 m of 25 cm cells
  EXPECT_EQ(tree, 16);
  EXPECT_EQ(road, 256 - 32);                           // the edge-on wall covers no cell
  EXPECT_EQ(truth.Label(-1, 0), TopDownTruth::kNone);  // outside the map's tiles
}

TEST(TopDown, ScoresCountTheStreakAsShadowAndLeaveTheCanopyOut) {
  const Scene scene;
  const nlohmann::json score =
      EvaluateTopDown(scene.map, RenderTopDown(scene.world, scene.map), LabelSet::Load("road13"));
  EXPECT_EQ(score["scored_cells"], 240);  // 256 less the 16 under the canopy
  EXPECT_EQ(score["excluded_cells"], 16);
  EXPECT_EQ(score["vehicle_cells_mapped"], 32);
  EXPECT_EQ(score["vehicle_cells_true"], 16);
  EXPECT_DOUBLE_EQ(score["accuracy"].get<double>(), 224.0 / 240);
  EXPECT_DOUBLE_EQ(score["vehicle_iou"].get<double>(), 0.5);          // 16 / (16 + 16)
  EXPECT_DOUBLE_EQ(score["shadow_share"].get<double>(), 16.0 / 240);  // the streak over road
}

// With the cameras' path, the same cells by distance from it: here one camera at the corner
// (0, 0); the streak (2-3 m away) falls in the first band, which alone has errors.
TEST(TopDown, BandsByDistanceFromThePath) {
  const Scene scene;
  const nlohmann::json score = EvaluateTopDown(scene.map, RenderTopDown(scene.world, scene.map),
                                               LabelSet::Load("road13"), {}, {{0, -1.65, 0}});
  int near = 0, far = 0;  // scored cells whose centre is within 4 m, and 4-8 m
  for (int cz = 0; cz < 16; ++cz) {
    for (int cx = 0; cx < 16; ++cx) {
      if (cx >= 12 && cz >= 12) continue;  // under the canopy
      (std::hypot((cx + 0.5) * 0.25, (cz + 0.5) * 0.25) < 4 ? near : far) += 1;
    }
  }
  const nlohmann::json& bands = score.at("bands");
  ASSERT_EQ(bands.size(), kMeshBandEdgesM.size() - 1);
  EXPECT_EQ(bands[0]["count"], near);
  EXPECT_DOUBLE_EQ(bands[0]["share_pct"].get<double>(), 100 * (near - 16.0) / near);
  EXPECT_EQ(bands[1]["count"], far);
  EXPECT_DOUBLE_EQ(bands[1]["share_pct"].get<double>(), 100.0);
  EXPECT_EQ(bands[2]["count"], 0);
  EXPECT_EQ(near + far, 240);
}

TEST(TopDown, AWorldWithoutLabelsIsAnError) {
  Scene scene;
  scene.world.face_labels.clear();
  EXPECT_NE(testing::ErrorOf([&] { RenderTopDown(scene.world, scene.map); }).find("face labels"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
