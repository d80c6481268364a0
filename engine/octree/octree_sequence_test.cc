// BuildOctreeSequence over a dataset on disk: the small synthetic street's ground-truth depth
// and labels at its poses, into the three octree files, scored against the world.

#include "octree/octree_sequence.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "io/pfm.h"
#include "io/project.h"
#include "small_street.h"
#include "stereo/depth_sequence.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

class OctreeSequenceTest : public testing::SmallStreetTest<6> {};

TEST_F(OctreeSequenceTest, BuildsScoresAndWritesTheLabelledTree) {
  const Dataset street = Street();
  OctreeSequenceOptions options;
  options.gt_labels = true;
  options.skip = {4};
  options.eval_stride = 2;
  const fs::path out = Dir() / "labelled";
  const OctreeSequenceSummary summary =
      BuildOctreeSequence(street, street.poses(), options, out, NullProgress());
  EXPECT_EQ(summary.frames, 5);
  EXPECT_EQ(summary.skipped, 1);
  EXPECT_GT(summary.points, 0);
  EXPECT_EQ(summary.labelled_points, summary.points);  // every pixel with depth has a class
  EXPECT_FALSE(summary.crf.is_null());
  const nlohmann::json& occupancy = summary.evaluation.at("occupancy");
  const double before = summary.evaluation.at("labels_before_crf").at("accuracy_pct");
  const double after = summary.evaluation.at("labels_after_crf").at("accuracy_pct");
  std::printf(
      "%lld points; occupied near the surface %.2f %%, free off it %.2f %%; labels %.2f "
      "-> %.2f %%\n",
      static_cast<long long>(summary.points),
      occupancy.at("occupied_near_surface_pct").get<double>(),
      occupancy.at("free_off_surface_pct").get<double>(), before, after);
  // Deterministic. Measured: 8,730 points; 100.00 % of the occupied leaves near the surface,
  // 98.15 % of the free ones off it; labels 99.88 % right as inserted, 98.63 % after the CRF,
  // which smooths exact labels a little (it is there for sparse and noisy ones:
  // octree_synth_test).
  EXPECT_EQ(summary.points, 8730);
  EXPECT_GT(occupancy.at("occupied_near_surface_pct").get<double>(), 99.9);
  EXPECT_NEAR(occupancy.at("free_off_surface_pct").get<double>(), 98.15, 0.1);
  EXPECT_NEAR(before, 99.88, 0.1);
  EXPECT_NEAR(after, 98.63, 0.2);
  // By distance from the path: the bands hold the occupied leaves within 30 m of a camera.
  int64_t banded = 0;
  for (const auto& band : occupancy.at("occupied_bands")) banded += band.at("count").get<int64_t>();
  EXPECT_GT(banded, 0);
  EXPECT_LE(banded, occupancy.at("occupied_leaves").get<int64_t>());

  for (const char* file :
       {project_files::kOctoMap, project_files::kSemanticOctree, project_files::kLabelledVoxels}) {
    EXPECT_TRUE(fs::exists(out / file)) << file;
  }
  const SemanticOctree read = SemanticOctree::Read(out / project_files::kSemanticOctree);
  EXPECT_EQ(read.Stats(), summary.tree);
}

TEST_F(OctreeSequenceTest, OccupancyAloneFromADepthFolderAndItsErrors) {
  const Dataset street = Street();
  const fs::path depth = Dir() / "depth";
  fs::create_directories(depth);
  for (int i = 0; i < street.size(); ++i) {
    WritePfm(DepthMapPath(depth, i), street.LoadFrame(i, {.ground_truth = true}).gt_depth);
  }
  OctreeSequenceOptions options;
  options.depth_dir = depth;
  options.stride = 8;
  const OctreeSequenceSummary summary =
      BuildOctreeSequence(street, street.poses(), options, Dir() / "plain", NullProgress());
  EXPECT_EQ(summary.frames, 6);
  EXPECT_EQ(summary.labelled_points, 0);
  EXPECT_TRUE(summary.crf.is_null());
  EXPECT_FALSE(summary.evaluation.contains("labels_before_crf"));
  EXPECT_TRUE(summary.evaluation.contains("occupancy"));

  EXPECT_NE(testing::ErrorOf([&] {
              BuildOctreeSequence(street, {street.poses().begin(), street.poses().begin() + 2},
                                  options, Dir() / "few", NullProgress());
            }).find("2 poses"),
            std::string::npos);
  WritePfm(DepthMapPath(depth, 2), cv::Mat(4, 4, CV_32FC1, cv::Scalar(3)));
  const std::string error = testing::ErrorOf(
      [&] { BuildOctreeSequence(street, street.poses(), options, Dir() / "bad", NullProgress()); });
  EXPECT_NE(error.find("depth map of frame 2 does not match the images"), std::string::npos)
      << error;
  EXPECT_FALSE(fs::exists(Dir() / "bad" / project_files::kSemanticOctree));
}

}  // namespace
}  // namespace semap
