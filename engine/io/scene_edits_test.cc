#include "io/scene_edits.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "testing.h"

namespace semap {
namespace {

SceneEdits Parse(const std::string& text) {
  return SceneEdits::FromJson(nlohmann::json::parse(text), "edits.json");
}

TEST(SceneEdits, TheEditListRoundTripsAndBadEditsNameTheirIndex) {
  const SceneEdits edits = Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
    {"op": "move", "instance": 17, "translate": [1.5, 0, -3.0], "rotate_deg": 90},
    {"op": "delete", "instance": 22},
    {"op": "duplicate", "instance": 17, "translate": [0, 0, 6.0]},
    {"op": "insert", "model": "sedan", "color": [40, 60, 160], "position": [3.0, 0, 25.0],
     "yaw_deg": 0}]})");
  ASSERT_EQ(edits.edits.size(), 4u);
  EXPECT_EQ(edits.edits[0].rotate_deg, 90);
  EXPECT_EQ(edits.edits[3].model, "sedan");
  EXPECT_EQ(SceneEdits::FromJson(edits.ToJson(), "again").ToJson(), edits.ToJson());
  const auto error = [](const std::string& edit) {
    return testing::ErrorOf([&] {
      Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
        {"op": "delete", "instance": 3}, )" +
            edit + "]}");
    });
  };
  EXPECT_NE(error(R"({"op": "fly", "instance": 3})").find("edit 1: unknown op"), std::string::npos);
  nlohmann::json nan = edits.ToJson();
  nan["edits"][0]["translate"][0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(testing::ErrorOf([&] {
              SceneEdits::FromJson(nan, "edits.json");
            }).find("edit 0: \"translate\" must hold three finite numbers"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "move", "instance": 2.5})").find("edit 1: \"instance\" must be an id"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "delete", "instance": 3, "translate": [0, 0, 1]})")
                .find("edit 1: \"translate\" is not a key of delete"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "insert", "color": [1, 2, 3]})").find("edit 1: insert needs \"model\""),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([] {
              Parse(R"({"format": "semap-scene-edits", "version": 2,
                                            "edits": []})");
            }).find("version 2"),
            std::string::npos);
}

// A turn by a positive angle goes to the left: +z (forward) turns towards -x.
TEST(SceneEdits, APositiveTurnGoesLeft) {
  const Eigen::Vector3d forward = SceneEditYaw(90) * Eigen::Vector3d::UnitZ();
  EXPECT_TRUE(forward.isApprox(-Eigen::Vector3d::UnitX(), 1e-12)) << forward.transpose();
}

}  // namespace
}  // namespace semap
