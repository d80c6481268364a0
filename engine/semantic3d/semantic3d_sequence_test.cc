// The labelled mesh of a whole dataset (LabelMeshSequence) and its two scores: the mesh rendered
// back into the frames (EvaluateReprojection) and its faces against the world's
// (EvaluateFaceLabels), on hand-built meshes with known answers and on the small synthetic
// street, whose own world mesh is the exact answer.

#include "semantic3d/semantic3d_sequence.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "io/ply.h"
#include "semantic3d/labelled_mesh_io.h"
#include "small_street.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

// A triangle of side 1 in the plane z = `z`, its corner at (x, 0).
void AddTriangle(TriangleMesh& mesh, float x, float z, uint8_t label) {
  const int first = static_cast<int>(mesh.vertices.size());
  mesh.vertices.insert(mesh.vertices.end(), {{x, 0, z}, {x + 1, 0, z}, {x, 1, z}});
  mesh.faces.emplace_back(first, first + 1, first + 2);
  mesh.face_labels.push_back(label);
}

TEST(EvaluateFaceLabels, ComparesEachNearFaceWithTheNearestReferenceFace) {
  const LabelSet labels = LabelSet::Load("road13");
  TriangleMesh reference;
  AddTriangle(reference, 0, 0, 0);   // road
  AddTriangle(reference, 10, 0, 1);  // building
  TriangleMesh mesh;
  AddTriangle(mesh, 0, 0.1F, 0);   // 0.1 m above the road triangle, right
  AddTriangle(mesh, 10, 0.2F, 2);  // 0.2 m above the building one, called vehicle
  AddTriangle(mesh, 5, 0, 1);      // 4 m from either: not compared
  const GeometricLabelAccuracy accuracy =
      EvaluateFaceLabels(mesh, mesh.face_labels, reference, 0.3, labels);
  EXPECT_EQ(accuracy.faces, 3);
  EXPECT_EQ(accuracy.matched_faces, 2);
  EXPECT_EQ(accuracy.confusion.count(0, 0), 1);
  EXPECT_EQ(accuracy.confusion.count(1, 2), 1);
  EXPECT_EQ(accuracy.confusion.count(1, 1), 0);
  EXPECT_DOUBLE_EQ(accuracy.confusion.Summary().global_accuracy, 0.5);
  // A threshold below 0.2 m leaves the building triangle out too.
  const GeometricLabelAccuracy tight =
      EvaluateFaceLabels(mesh, mesh.face_labels, reference, 0.15, labels);
  EXPECT_EQ(tight.matched_faces, 1);
  EXPECT_DOUBLE_EQ(tight.confusion.Summary().global_accuracy, 1.0);
}

class Semantic3dSequenceTest : public testing::SmallStreetTest<6> {};

// The world mesh rendered into the frames is their ground truth: its own face labels score
// (nearly) every covered pixel right, a mesh labelled road everywhere only the road's share.
TEST_F(Semantic3dSequenceTest, TheWorldsOwnLabelsReprojectOntoTheGroundTruth) {
  const Dataset street = Street();
  const LabelSet labels = LabelSet::Load(*street.gt_label_set());
  const TriangleMesh world = ReadPlyMesh(*street.world_mesh());
  ASSERT_EQ(world.face_labels.size(), world.faces.size());
  const std::vector<uint8_t> all_road(world.faces.size(), 0);
  FrameLabelSource truth;
  truth.ground_truth = true;
  const LabelEvaluation e =
      EvaluateReprojection(street, street.poses(), world, {world.face_labels, all_road}, truth,
                           {0, 2, 4}, 30.0, labels, NullProgress());
  ASSERT_EQ(e.meshes.size(), 2U);
  EXPECT_EQ(e.image.frames().size(), 3U);
  EXPECT_GT(e.covered_pixels, 0);
  EXPECT_LE(e.covered_pixels, e.gt_pixels);
  EXPECT_EQ(e.image.Summary().pixels, e.covered_pixels);
  EXPECT_DOUBLE_EQ(e.image.Summary().global_accuracy, 1.0);
  std::printf("world labels reprojected: %.4f %% right, all-road %.4f %%\n",
              100 * e.meshes[0].Summary().global_accuracy,
              100 * e.meshes[1].Summary().global_accuracy);
  // Measured: 100.0000 % (the images were rendered from this mesh; the bound leaves room for a
  // few pixels on label edges); road is 46.46 % of the covered pixels.
  EXPECT_GT(e.meshes[0].Summary().global_accuracy, 0.99999);
  int64_t road = 0;
  for (int c = 0; c <= labels.num_classes(); ++c) road += e.image.count(0, c);
  EXPECT_DOUBLE_EQ(e.meshes[1].Summary().global_accuracy,
                   static_cast<double>(road) / e.covered_pixels);
}

// LabelMeshSequence labels the world mesh from the frames' ground truth: the faces the frames
// see get their own label back, the file round-trips, and bad input names the problem.
TEST_F(Semantic3dSequenceTest, LabellingTheWorldMeshFromItsGroundTruthGivesItsLabelsBack) {
  const Dataset street = Street();
  FrameLabelSource truth;
  truth.ground_truth = true;
  Semantic3dOptions options;
  options.labelling.method = MeshLabelMethod::kVote;
  const fs::path out = Dir() / "vote";
  const Semantic3dSummary summary = LabelMeshSequence(street, street.poses(), *street.world_mesh(),
                                                      truth, options, out, NullProgress());
  const TriangleMesh world = ReadPlyMesh(*street.world_mesh());
  EXPECT_EQ(summary.frames, 6);
  EXPECT_EQ(summary.faces, world.faces.size());
  EXPECT_GT(summary.unseen_faces, 0);  // the world reaches far beyond six frames
  EXPECT_LT(summary.unseen_faces, static_cast<int64_t>(world.faces.size()));
  // Measured: 100.0 % of the reprojected pixels and of the image labels.
  EXPECT_GT(summary.evaluation["reprojected_mesh"]["global_pct"].get<double>(), 99.95);
  EXPECT_EQ(summary.evaluation["image_labels"]["global_pct"].get<double>(), 100.0);
  // Faces against the world by distance from the path: here the world against itself, so every
  // matched face within 30 m of a camera is right, except unseen ones (void).
  const nlohmann::json& world_faces = summary.evaluation["faces_vs_world"];
  int64_t banded = 0;
  for (const auto& band : world_faces["bands"]) banded += band["count"].get<int64_t>();
  EXPECT_GT(banded, 0);
  EXPECT_LE(banded, world_faces["matched_faces"].get<int64_t>());
  EXPECT_GT(world_faces["bands"][0]["count"].get<int64_t>(), 0);

  const LabelledMesh written =
      ReadLabelledMesh(out / "labelled_mesh.ply", LabelSet::Load(*street.gt_label_set()));
  ASSERT_EQ(written.mesh.face_labels.size(), world.faces.size());
  int64_t seen = 0, same = 0;
  for (size_t f = 0; f < world.faces.size(); ++f) {
    if (written.mesh.face_labels[f] == 255) continue;
    ++seen;
    same += written.mesh.face_labels[f] == world.face_labels[f] ? 1 : 0;
  }
  EXPECT_EQ(seen, static_cast<int64_t>(world.faces.size()) - summary.unseen_faces);
  std::printf("%lld of %lld seen faces keep their label, reprojected %.2f %%\n",
              static_cast<long long>(same), static_cast<long long>(seen),
              summary.evaluation["reprojected_mesh"]["global_pct"].get<double>());
  // Measured: 3,780 of the 3,781 seen faces; the other takes a neighbouring class's pixels.
  EXPECT_GE(same, seen - 2);
  EXPECT_GT(seen, 3000);

  EXPECT_NE(testing::ErrorOf([&] {
              LabelMeshSequence(street, {street.poses().begin(), street.poses().begin() + 3},
                                *street.world_mesh(), truth, options, Dir() / "few",
                                NullProgress());
            }).find("3 poses for 6 frames"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              LabelMeshSequence(street, street.poses(), Dir() / "no.ply", truth, options,
                                Dir() / "none", NullProgress());
            }).find("no.ply"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
