#include "synth/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "core/error.h"
#include "core/label_set.h"
#include "io/kitti.h"
#include "synth/drive.h"
#include "synth/noise.h"
#include "synth/random.h"
#include "testing.h"

namespace semap::synth {
namespace {

using testing::ErrorOf;

World SmallWorld(uint64_t seed) {
  WorldOptions options;
  options.seed = seed;
  return BuildWorld(options, GenerateDrive(20, 0.8, seed, options.Layout()));
}

TEST(Random, DistributionsArePortableAndInRange) {
  Rng a(7), b(7);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.Uniform(2, 3);
    EXPECT_EQ(u, b.Uniform(2, 3));
    EXPECT_GE(u, 2);
    EXPECT_LT(u, 3);
    const int k = a.UniformInt(-2, 2);
    EXPECT_EQ(k, b.UniformInt(-2, 2));
    EXPECT_GE(k, -2);
    EXPECT_LE(k, 2);
  }
  // HashGaussian has unit variance.
  double sum = 0, sum2 = 0;
  for (uint64_t i = 0; i < 20000; ++i) {
    const double g = HashGaussian(i);
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / 20000, 0, 0.03);
  EXPECT_NEAR(sum2 / 20000, 1, 0.05);
}

TEST(Noise, FilteredPulseAveragesToTheDutyCycle) {
  EXPECT_DOUBLE_EQ(FilteredPulse(0.05, 1.0, 0.1, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(FilteredPulse(0.5, 1.0, 0.1, 0.0), 0.0);
  EXPECT_NEAR(FilteredPulse(0.37, 1.0, 0.1, 10.0), 0.1, 1e-9);
  // Octaves finer than two footprints vanish: a huge footprint leaves the mean (0).
  EXPECT_EQ(Fbm(1.3, 2.7, {1.0, 0.01, 0.5f}, 100.0, 3), 0.0f);
}

TEST(Drive, GeneratedDriveStartsAtTheOriginWithAJunctionAhead) {
  const DriveLayout layout;
  const Drive drive = GenerateDrive(50, 0.8, 3, layout);
  ASSERT_EQ(drive.world_from_cam.size(), 50u);
  EXPECT_TRUE(drive.world_from_cam.front().isApprox(Pose::Identity()));
  EXPECT_NEAR(PathLength(drive.world_from_cam), 49 * 0.8, 1e-3);
  ASSERT_GE(drive.street_centrelines.size(), 2u);  // the driven road and a crossing one
  // The crossing road passes within 45 m ahead of frame 0.
  const StreetNetwork streets({drive.street_centrelines[1]});
  EXPECT_LT(streets.DistanceTo({-1.75, 34}, 100), 8.0);
  // The road centre is half a lane left of the camera.
  const StreetNetwork driven({drive.street_centrelines[0]});
  EXPECT_NEAR(driven.DistanceTo({0, 10}, 100), 1.75, 1e-3);
}

TEST(World, SameSeedGivesTheSameWorldAndAnotherSeedAnother) {
  const World a = SmallWorld(5), b = SmallWorld(5), c = SmallWorld(6);
  const TriangleMesh scene_a = a.SceneMesh(), scene_b = b.SceneMesh();
  ASSERT_EQ(scene_a.num_faces(), scene_b.num_faces());
  EXPECT_EQ(scene_a.vertices, scene_b.vertices);
  EXPECT_EQ(scene_a.face_labels, scene_b.face_labels);
  EXPECT_EQ(scene_a.face_instances, scene_b.face_instances);
  EXPECT_NE(scene_a.vertices, c.SceneMesh().vertices);
}

// The parked cars stand apart from the static model, one object per instance, in id order.
TEST(World, ParkedCarsArePlacedObjectsOfTheirOwn) {
  const World world = SmallWorld(1);
  ASSERT_FALSE(world.objects.empty());
  uint32_t previous = 0;
  for (const PlacedObject& object : world.objects) {
    EXPECT_GT(object.instance, previous);
    previous = object.instance;
    EXPECT_EQ(world.instances[object.instance - 1].kind, "parked_car");
    for (const uint32_t id : object.model.mesh.face_instances) ASSERT_EQ(id, object.instance);
  }
  for (const uint32_t id : world.static_model.mesh.face_instances) {
    ASSERT_TRUE(id == 0 || world.instances[id - 1].kind != "parked_car") << id;
  }
}

TEST(World, EveryFaceHasAClassAnInstanceAndASurface) {
  const World world = SmallWorld(1);
  const LabelSet labels = LabelSet::Load("road13");
  std::vector<int> faces_per_class(labels.num_classes(), 0);
  std::vector<const Model*> models = {&world.static_model};
  for (const PlacedObject& object : world.objects) models.push_back(&object.model);
  for (const Model* model : models) {
    const auto& mesh = model->mesh;
    ASSERT_EQ(mesh.face_labels.size(), mesh.num_faces());
    ASSERT_EQ(mesh.face_instances.size(), mesh.num_faces());
    ASSERT_EQ(model->face_surfaces.size(), mesh.num_faces());
    for (size_t f = 0; f < mesh.num_faces(); ++f) {
      ASSERT_TRUE(labels.IsClass(mesh.face_labels[f]));
      ASSERT_LT(model->face_surfaces[f], model->surfaces.size());
      const uint32_t instance = mesh.face_instances[f];
      ASSERT_LE(instance, world.instances.size());
      if (instance > 0) {
        EXPECT_EQ(world.instances[instance - 1].label, mesh.face_labels[f]);
      }
      ++faces_per_class[mesh.face_labels[f]];
    }
  }
  for (const char* name :
       {"road", "building", "vehicle", "pedestrian", "pavement", "tree", "misc-vegetation",
        "street-bollard", "shop-sign", "post-pole", "wall-fence", "street-signage"}) {
    EXPECT_GT(faces_per_class[labels.IdOfOrThrow(name)], 0) << name;
  }
  for (size_t i = 0; i < world.instances.size(); ++i) EXPECT_EQ(world.instances[i].id, i + 1);
}

TEST(World, FacesAreOrientedOutwards) {
  // Objects are unions of closed solids with counter-clockwise faces seen from outside, so
  // each instance encloses a positive signed volume (an inverted part would subtract its own).
  const World world = SmallWorld(2);
  const TriangleMesh mesh = world.SceneMesh();
  std::vector<double> volume(world.instances.size() + 1, 0.0);
  std::vector<Eigen::Vector3d> reference(world.instances.size() + 1, Eigen::Vector3d::Zero());
  std::vector<bool> has_reference(world.instances.size() + 1, false);
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const uint32_t id = mesh.face_instances[f];
    const auto& face = mesh.faces[f];
    const Eigen::Vector3d a = mesh.vertices[face[0]].cast<double>();
    const Eigen::Vector3d b = mesh.vertices[face[1]].cast<double>();
    const Eigen::Vector3d c = mesh.vertices[face[2]].cast<double>();
    if (id == 0) {
      // Ground and markings face up (-y); kerb faces are vertical.
      EXPECT_LE((b - a).cross(c - a).y(), 1e-9) << "face " << f;
      continue;
    }
    if (!has_reference[id]) reference[id] = a, has_reference[id] = true;
    const Eigen::Vector3d r = reference[id];
    volume[id] += (a - r).dot((b - r).cross(c - r)) / 6;
  }
  for (size_t id = 1; id < volume.size(); ++id) {
    if (!has_reference[id]) continue;
    EXPECT_GT(volume[id], 0) << "instance " << id << " (" << world.instances[id - 1].kind << ")";
  }
}

TEST(World, ObjectsStayOffTheRoadsAlongARealTrajectory) {
  SEMAP_REQUIRE_SHARED_DATA("kitti00-poses/00.txt");
  const std::vector<Pose> poses = ReadKittiPoses(testing::SharedDataDir() / "kitti00-poses/00.txt");
  WorldOptions options;
  // The first 1200 frames include a loop back onto an earlier street and ~10 m of climb.
  const Drive drive = DriveAlongPoses(poses, 1200, 1, options.Layout());
  const GroundHeight ground(drive.camera_path, options.camera_height_m, 60);
  for (size_t i = 0; i < drive.world_from_cam.size(); i += 50) {
    const Vec3 c = drive.world_from_cam[i].translation();
    EXPECT_NEAR(ground.RoadY(Horizontal(c)) - c.y(), options.camera_height_m, 0.15)
        << "frame " << i;
  }
  const World world = BuildWorld(options, drive);
  const StreetNetwork streets(drive.street_centrelines);
  const double road_m = options.Limits().road_m;
  const LabelSet labels = LabelSet::Load("road13");
  const uint8_t building = labels.IdOfOrThrow("building");
  const auto& mesh = world.static_model.mesh;
  int checked = 0;
  for (size_t f = 0; f < mesh.num_faces(); f += 7) {
    if (mesh.face_labels[f] != building) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d xz = Horizontal(mesh.vertices[mesh.faces[f][k]].cast<double>());
      ASSERT_GE(streets.DistanceTo(xz, 50), road_m + options.pavement_width_m) << "face " << f;
    }
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(WorldOptions, CheckExplainsWhatIsWrong) {
  EXPECT_NO_THROW(WorldOptions().Check());
  WorldOptions o;
  o.parked_car_density = 1.5;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("parked_car_density"), std::string::npos);
  o = WorldOptions();
  o.corridor_m = 10;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("corridor_m"), std::string::npos);
  o = WorldOptions();
  o.min_building_height_m = 30;
  EXPECT_NE(ErrorOf([&] { o.Check(); }).find("building heights"), std::string::npos);
  o = WorldOptions();
  o.ground_cell_m = 0;
  EXPECT_NE(
      ErrorOf([&] { BuildWorld(o, GenerateDrive(2, 1, 1, o.Layout())); }).find("ground_cell_m"),
      std::string::npos);
}

}  // namespace
}  // namespace semap::synth
