// FuseSequence over a dataset on disk: the small synthetic street's ground-truth depth (or a
// folder of depth maps) at its poses, with the frames it cannot use skipped and named.

#include "fusion/fusion_sequence.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>

#include "io/pfm.h"
#include "io/project.h"
#include "small_street.h"
#include "stereo/depth_sequence.h"
#include "testing.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

class FuseSequenceTest : public testing::SmallStreetTest<8> {};

TEST_F(FuseSequenceTest, FusesTheTruthAndSkipsTheFramesItCannotUse) {
  const Dataset street = Street();
  std::vector<Pose> poses = street.poses();
  poses[5].translation().x() = std::numeric_limits<double>::quiet_NaN();
  FusionSequenceOptions options;
  options.skip = {2};
  const fs::path out = Dir() / "truth";
  const FusionSequenceSummary summary = FuseSequence(street, poses, options, out, NullProgress());
  EXPECT_EQ(summary.frames, 6);
  EXPECT_EQ(summary.skipped, 2);
  ASSERT_EQ(summary.warnings.size(), 1U);  // a listed frame is left out silently
  EXPECT_EQ(summary.warnings[0]["frame"], 5);
  EXPECT_NE(summary.warnings[0]["problem"].get<std::string>().find("not finite"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(out / project_files::kMesh));
  int tile_files = 0;  // tile_<x>_<z>.tsdf beside its mesh tile_<x>_<z>.ply
  for (const auto& entry : fs::directory_iterator(out / project_files::kTiles)) {
    tile_files += entry.path().extension() == ".tsdf" ? 1 : 0;
  }
  EXPECT_EQ(summary.totals.tiles, tile_files);
  EXPECT_EQ(summary.totals.tiles, 2);
  const double accuracy = summary.accuracy.at("accuracy_pct");
  const double completeness = summary.accuracy.at("completeness_pct");
  std::printf("truth: accuracy %.2f %%, completeness %.2f %%, %zu faces\n", accuracy, completeness,
              summary.totals.faces);
  // Measured: 99.24 % / 98.81 % (exact depth and poses: what is off is the voxel grid's own
  // discretisation at thin objects and corners).
  EXPECT_NEAR(accuracy, 99.24, 0.1);
  EXPECT_NEAR(completeness, 98.81, 0.1);
  // By distance from the path: every vertex and sample lies within the 12 m fusion range of a
  // camera, so the bands hold all of them and add up to the whole.
  const nlohmann::json& bands = summary.accuracy.at("bands");
  double vertices = 0, accurate = 0;
  for (const auto& b : bands) {
    vertices += b.at("vertices").get<double>();
    accurate += b.at("vertices").get<double>() * b.at("accuracy_pct").get<double>() / 100;
  }
  EXPECT_EQ(vertices, summary.accuracy.at("vertices").get<double>());
  EXPECT_NEAR(100 * accurate / vertices, accuracy, 1e-9);
  EXPECT_EQ(bands.back().at("vertices"), 0);  // 20-30 m: beyond the range
}

TEST_F(FuseSequenceTest, ReadsADepthFolderAndNamesAMissingOrMisSizedMap) {
  const Dataset street = Street();
  const fs::path depth = Dir() / "depth";
  fs::create_directories(depth);
  for (int i = 0; i < street.size(); ++i) {
    if (i == 3) continue;  // a frame the depth stage could not make
    WritePfm(DepthMapPath(depth, i), street.LoadFrame(i, {.ground_truth = true}).gt_depth);
  }
  FusionSequenceOptions options;
  options.depth_dir = depth;
  options.evaluate = false;
  const FusionSequenceSummary summary =
      FuseSequence(street, street.poses(), options, Dir() / "folder", NullProgress());
  EXPECT_EQ(summary.frames, 7);
  ASSERT_EQ(summary.warnings.size(), 1U);
  EXPECT_EQ(summary.warnings[0]["frame"], 3);
  EXPECT_TRUE(summary.accuracy.is_null());

  WritePfm(DepthMapPath(depth, 3), cv::Mat(10, 20, CV_32FC1, cv::Scalar(5)));
  const std::string error = testing::ErrorOf(
      [&] { FuseSequence(street, street.poses(), options, Dir() / "bad", NullProgress()); });
  EXPECT_NE(error.find("000003.pfm"), std::string::npos) << error;
  EXPECT_NE(error.find("depth map is 20x10"), std::string::npos) << error;
  EXPECT_NE(testing::ErrorOf([&] {
              FuseSequence(street, {street.poses().begin(), street.poses().begin() + 4}, options,
                           Dir() / "few", NullProgress());
            }).find("4 poses for 8 frames"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
