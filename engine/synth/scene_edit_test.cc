#include "synth/scene_edit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "synth/drive.h"
#include "testing.h"

namespace semap::synth {
namespace {

class SceneEditTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    WorldOptions options;
    world_ = new World(BuildWorld(options, GenerateDrive(40, 0.8, 1, options.Layout())));
  }
  static void TearDownTestSuite() { delete world_; }
  static World* world_;

  static SceneEdits Parse(const std::string& text) {
    return SceneEdits::FromJson(nlohmann::json::parse(text), "edits.json");
  }
  static const PlacedObject& Find(const World& world, uint32_t id) {
    for (const PlacedObject& o : world.objects) {
      if (o.instance == id) return o;
    }
    throw Error("no object " + std::to_string(id));
  }
  // The bounding box of an object in the world.
  static std::pair<Eigen::Vector3d, Eigen::Vector3d> Box(const PlacedObject& o) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
    for (const auto& v : o.model.mesh.vertices) {
      const Eigen::Vector3d p = o.world_from_object * v.cast<double>();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    return {lo, hi};
  }
  // A parked car in the middle of the street: away from both ends of the world.
  static uint32_t SomeParkedCar() {
    for (const PlacedObject& o : world_->objects) {
      const auto [lo, hi] = Box(o);
      if (lo.z() > 10 && hi.z() < 20) return o.instance;
    }
    throw Error("no parked car between z = 10 and 20 m");
  }
};
World* SceneEditTest::world_ = nullptr;

// Applying: unknown instances and models, a non-vehicle without any_class and a moving vehicle
// moved are errors naming the edit; ids of untouched instances never change and new ones come
// after the largest.
TEST_F(SceneEditTest, EditsKeepIdsAndRefuseWhatTheyCannotDo) {
  World world = *world_;
  const uint32_t car = SomeParkedCar();
  const auto next = static_cast<uint32_t>(world.instances.size() + 1);
  const SceneEdits edits = Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
    {"op": "duplicate", "instance": )" +
                                 std::to_string(car) + R"(, "translate": [0, 0, 30]},
    {"op": "insert", "model": "van", "position": [0, 0, 40]},
    {"op": "delete", "instance": )" +
                                 std::to_string(car) + "}]}");
  const SceneEditReport report = ApplySceneEdits(world, edits, {});
  EXPECT_EQ(report.new_instances, (std::vector<uint32_t>{next, next + 1, 0}));
  EXPECT_EQ(world.instances.size(), world_->instances.size() + 2);
  EXPECT_EQ(world.instances[next].kind, "inserted_van");
  EXPECT_EQ(world.deleted, std::vector<uint32_t>{car});
  for (size_t i = 0; i < world_->instances.size(); ++i) {
    EXPECT_EQ(world.instances[i].id, world_->instances[i].id);
  }
  EXPECT_EQ(world.objects.size(), world_->objects.size() + 1);  // two added, one deleted
  for (const uint32_t id : Find(world, next).model.mesh.face_instances) ASSERT_EQ(id, next);

  const auto fails = [&](const std::string& edit, const SceneEditOptions& options = {}) {
    World copy = *world_;
    return testing::ErrorOf([&] {
      ApplySceneEdits(copy,
                      Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
                        {"op": "delete", "instance": )" +
                            std::to_string(car) + "}, " + edit + "]}"),
                      options);
    });
  };
  EXPECT_NE(fails(R"({"op": "move", "instance": 60000})").find("edit 1: unknown instance 60000"),
            std::string::npos);
  EXPECT_NE(fails(R"({"op": "move", "instance": )" + std::to_string(car) + "}")
                .find("edit 1: unknown instance " + std::to_string(car) + " (deleted"),
            std::string::npos);
  EXPECT_NE(fails(R"({"op": "insert", "model": "tank", "position": [0, 0, 5]})")
                .find("edit 1: unknown model \"tank\""),
            std::string::npos);
  EXPECT_NE(fails(R"({"op": "insert", "model": "sedan", "position": [0, 0, 5000]})")
                .find("edit 1: no ground under"),
            std::string::npos);
  uint32_t building = 0;
  for (const InstanceInfo& info : world_->instances) {
    if (info.kind == "building" && building == 0) building = info.id;
  }
  const std::string move_building =
      R"({"op": "move", "instance": )" + std::to_string(building) + R"(, "translate": [0, -1, 0]})";
  EXPECT_NE(
      fails(move_building)
          .find("edit 1: instance " + std::to_string(building) + " is a building, not a vehicle"),
      std::string::npos);
  // With any_class the building leaves the static model and rises by the translation's 1 m.
  World copy = *world_;
  ApplySceneEdits(
      copy,
      Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [)" + move_building + "]}"),
      {.any_class = true});
  double top = 1e30;  // of the building in the static model
  const TriangleMesh& mesh = world_->static_model.mesh;
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    if (mesh.face_instances[f] != building) continue;
    for (int c = 0; c < 3; ++c) top = std::min<double>(top, mesh.vertices[mesh.faces[f][c]].y());
  }
  EXPECT_NEAR(Box(Find(copy, building)).first.y() - top, -1, 1e-4);
}

// A moved vehicle turns about the vertical through its centre and lands on the ground under
// it: onto the pavement, 12 cm (the kerb) above the road, when moved there.
TEST_F(SceneEditTest, AMovedCarTurnsAboutItsCentreAndSnapsToTheGround) {
  World world = *world_;
  const uint32_t car = SomeParkedCar();
  const auto [lo, hi] = Box(Find(world, car));
  const Eigen::Vector3d centre = (lo + hi) / 2;
  const double outward = centre.x() > 0 ? 1 : -1;  // towards its pavement
  ApplySceneEdits(world,
                  Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
                    {"op": "move", "instance": )" +
                        std::to_string(car) + R"(, "translate": [)" +
                        std::to_string(2.2 * outward) + R"(, -5, 0], "rotate_deg": 90}]})"),
                  {});
  const auto [new_lo, new_hi] = Box(Find(world, car));
  // Turned by 90 degrees: its length now lies across the street.
  EXPECT_NEAR(new_hi.x() - new_lo.x(), hi.z() - lo.z(), 0.1);
  EXPECT_NEAR((new_lo.z() + new_hi.z()) / 2, centre.z(), 0.05);
  EXPECT_NEAR((new_lo.x() + new_hi.x()) / 2, centre.x() + 2.2 * outward, 0.05);
  // On the pavement: the kerb's height above where it stood (y is down), whatever the -5 m.
  EXPECT_NEAR(new_hi.y() - hi.y(), -WorldOptions().kerb_height_m, 0.02);
}

// A duplicate half a metre from its original overlaps it: a warning naming both, an error
// when strict.
TEST_F(SceneEditTest, AnOverlapIsAWarningOrWithStrictAnError) {
  const uint32_t car = SomeParkedCar();
  const SceneEdits edits = Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
    {"op": "duplicate", "instance": )" +
                                 std::to_string(car) + R"(, "translate": [0, 0, 0.5]}]})");
  World world = *world_;
  const SceneEditReport report = ApplySceneEdits(world, edits, {});
  ASSERT_EQ(report.warnings.size(), 1u);
  const std::string expected = "instance " + std::to_string(report.new_instances[0]) +
                               " overlaps instance " + std::to_string(car);
  EXPECT_NE(report.warnings[0].find(expected), std::string::npos) << report.warnings[0];
  World strict = *world_;
  EXPECT_NE(
      testing::ErrorOf([&] { ApplySceneEdits(strict, edits, {.strict = true}); }).find(expected),
      std::string::npos);
  // Moved into the empty lane it overlaps nothing.
  World clear = *world_;
  const double inward = Box(Find(*world_, car)).first.x() > 0 ? -1 : 1;
  EXPECT_TRUE(ApplySceneEdits(clear,
                              Parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [
                                {"op": "move", "instance": )" +
                                    std::to_string(car) + R"(, "translate": [)" +
                                    std::to_string(2.5 * inward) + ", 0, 0]}]}"),
                              {})
                  .warnings.empty());
}

}  // namespace
}  // namespace semap::synth
