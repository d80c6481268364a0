#include "semantic3d/mesh_scene_edit.h"

#include <gtest/gtest.h>

#include <map>
#include <opencv2/core.hpp>
#include <set>

#include "core/error.h"
#include "io/dataset.h"
#include "io/image_io.h"
#include "io/ply.h"
#include "small_street.h"
#include "synth/sequence.h"
#include "testing.h"

namespace semap {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

SceneEdits Edits(const std::string& list) {
  return SceneEdits::FromJson(
      nlohmann::json::parse(R"({"format": "semap-scene-edits", "version": 1, "edits": [)" + list +
                            "]}"),
      "test");
}

// A 20 x 20 m road of 0.5 m squares in the ground plane y = 0 (y down), with a 2 x 4 m "car"
// standing on it that shares the ground's edges: the squares under it are raised by 1.5 m and
// labelled vehicle, so that removing it leaves one closed hole in the road.
TriangleMesh RoadWithACar(const LabelSet& labels) {
  constexpr int n = 40;
  TriangleMesh mesh;
  for (int z = 0; z <= n; ++z) {
    for (int x = 0; x <= n; ++x) {
      const bool under = x > 18 && x < 22 && z > 16 && z < 24;  // vertices inside the car
      mesh.vertices.emplace_back(x * 0.5f - 10, under ? -1.5f : 0.0f, z * 0.5f);
    }
  }
  for (int z = 0; z < n; ++z) {
    for (int x = 0; x < n; ++x) {
      const int a = x + z * (n + 1), b = a + 1, c = a + n + 1, d = c + 1;
      const bool car = x >= 18 && x < 22 && z >= 16 && z < 24;
      for (const Eigen::Vector3i& t : {Eigen::Vector3i(a, d, b), Eigen::Vector3i(a, c, d)}) {
        mesh.faces.push_back(t);
        mesh.face_labels.push_back(labels.IdOfOrThrow(car ? "vehicle" : "road"));
      }
    }
  }
  return mesh;
}

TEST(MeshSceneEdit, AVehicleIsAComponentAndItsHoleIsFairedFlat) {
  const LabelSet labels = LabelSet::Load("road13");
  TriangleMesh mesh = RoadWithACar(labels);
  const std::vector<MeshInstance> vehicles = LabelMeshVehicles(mesh, labels, {});
  ASSERT_EQ(vehicles.size(), 1u);
  EXPECT_EQ(vehicles[0].id, 1u);
  EXPECT_EQ(vehicles[0].faces, 64u);  // 4 x 8 squares
  TriangleMesh edited = mesh;
  const MeshSceneEditReport report =
      ApplyMeshSceneEdits(edited, Edits(R"({"op": "delete", "instance": 1})"), labels, {});
  EXPECT_EQ(report.removed, std::vector<uint32_t>{1});
  EXPECT_EQ(report.holes_faired, 1);
  EXPECT_EQ(report.holes_triangulated, 0);
  ASSERT_GT(report.patch_faces, 0u);
  // The patch: road, flat (the fairing of a flat neighbourhood), and it closes the hole: no
  // vehicle face is left and the mesh's area is the road's again.
  double area = 0;
  for (size_t f = 0; f < edited.num_faces(); ++f) {
    EXPECT_EQ(edited.face_labels[f], labels.IdOfOrThrow("road"));
    const auto& t = edited.faces[f];
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(edited.vertices[t[c]].y(), 0, 1e-4);
    area += 0.5 * (edited.vertices[t[1]] - edited.vertices[t[0]])
                      .cross(edited.vertices[t[2]] - edited.vertices[t[0]])
                      .norm();
  }
  EXPECT_NEAR(area, 400, 1e-3);
  // With --void the same patch is void.
  TriangleMesh voided = mesh;
  MeshSceneEditOptions options;
  options.fill_vacated = false;
  ApplyMeshSceneEdits(voided, Edits(R"({"op": "delete", "instance": 1})"), labels, options);
  EXPECT_EQ(std::count(voided.face_labels.begin(), voided.face_labels.end(), labels.void_id()),
            static_cast<long>(voided.num_faces() - (mesh.num_faces() - 64)));
}

// A moved car turns about its centre, moves, and lands on the ground; a duplicate gets the next
// id; an insert, an unknown instance and a road face are refused naming the edit.
TEST(MeshSceneEdit, MovesDuplicatesAndRefuses) {
  const LabelSet labels = LabelSet::Load("road13");
  TriangleMesh mesh = RoadWithACar(labels);
  const MeshSceneEditReport report = ApplyMeshSceneEdits(
      mesh, Edits(R"({"op": "move", "instance": 1, "translate": [5, -3, 0], "rotate_deg": 90},
               {"op": "duplicate", "instance": 1, "translate": [0, 0, 5]})"),
      labels, {});
  EXPECT_EQ(report.new_instances, (std::vector<uint32_t>{0, 2}));
  std::map<uint32_t, std::pair<Eigen::Vector3f, Eigen::Vector3f>> boxes;
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const uint32_t id = mesh.face_instances[f];
    if (id == 0) continue;
    auto [it, inserted] =
        boxes.try_emplace(id, Eigen::Vector3f::Constant(1e9), Eigen::Vector3f::Constant(-1e9));
    for (int c = 0; c < 3; ++c) {
      it->second.first = it->second.first.cwiseMin(mesh.vertices[mesh.faces[f][c]]);
      it->second.second = it->second.second.cwiseMax(mesh.vertices[mesh.faces[f][c]]);
    }
  }
  ASSERT_EQ(boxes.size(), 2u);
  const auto& [lo, hi] = boxes[1];
  // Was x in [-1, 1], z in [8, 12]; turned a quarter it spans 4 m in x around x = 5.
  EXPECT_NEAR(hi.x() - lo.x(), 4, 1e-4);
  EXPECT_NEAR(hi.z() - lo.z(), 2, 1e-4);
  EXPECT_NEAR((lo.x() + hi.x()) / 2, 5, 1e-4);
  EXPECT_NEAR(hi.y(), 0, 1e-4);  // on the road, whatever the -3
  EXPECT_NEAR((boxes[2].first.z() + boxes[2].second.z()) / 2, 15, 1e-4);  // the duplicate

  const auto fails = [&](const std::string& edit) {
    TriangleMesh copy = RoadWithACar(labels);
    return testing::ErrorOf([&] { ApplyMeshSceneEdits(copy, Edits(edit), labels, {}); });
  };
  EXPECT_NE(fails(R"({"op": "insert", "model": "sedan", "position": [0, 0, 0]})")
                .find("edit 0: insert needs a model library"),
            std::string::npos);
  EXPECT_NE(fails(R"({"op": "delete", "instance": 7})").find("edit 0: unknown instance 7"),
            std::string::npos);
}

// On the synthetic world mesh, whose instances are the ground truth's: they are kept (its cars
// are closed boxes and cylinders sharing no edge, which components would split); a deleted
// car's pixels show the street behind it, all labelled (the world's ground is whole).
TEST(MeshSceneEdit, AWorldMeshKeepsItsInstancesAndTheStreetShowsBehindADeletedCar) {
  ScratchDir dir;
  WriteSynthSequence(testing::SmallStreetOptions(8), dir / "world", NullProgress());
  const Dataset dataset = Dataset::Open(dir / "world");
  const LabelSet labels = LabelSet::Load("road13");
  TriangleMesh world = ReadPlyMesh(*dataset.world_mesh());
  const std::vector<uint32_t> truth = world.face_instances;
  const std::vector<MeshInstance> instances = LabelMeshVehicles(world, labels, {});
  EXPECT_EQ(world.face_instances, truth);
  std::vector<MeshInstance> vehicles;
  for (const MeshInstance& m : instances) {
    if (m.label == labels.IdOfOrThrow("vehicle")) vehicles.push_back(m);
  }
  ASSERT_GE(vehicles.size(), 10u);
  // Delete the car frame 4 sees most of.
  const cv::Mat seen = ReadImage(*dataset.frames()[4].gt_instances);
  const MeshInstance& biggest = *std::max_element(
      vehicles.begin(), vehicles.end(), [&](const MeshInstance& a, const MeshInstance& b) {
        return cv::countNonZero(seen == a.id) < cv::countNonZero(seen == b.id);
      });
  TriangleMesh edited = world;
  const MeshSceneEditReport report = ApplyMeshSceneEdits(
      edited, Edits(R"({"op": "delete", "instance": )" + std::to_string(biggest.id) + "}"), labels,
      {});
  EXPECT_EQ(report.patch_faces, 0u);  // a closed solid shares no edge with the ground
  const std::vector<Pose>& poses = dataset.poses();
  const VacatedPixels vacated =
      CountVacatedPixels(dataset, poses, world, edited, report.removed, labels, 1e4);
  EXPECT_GT(vacated.vacated, 1000);
  EXPECT_EQ(vacated.filled, vacated.vacated);
}

}  // namespace
}  // namespace semap
