// Where a command's camera poses come from (PoseSource): the dataset's, the project's odometry,
// the poses the project's stages ran on, or a file; and what it says when they are missing.

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/dataset.h"
#include "io/kitti.h"
#include "io/project.h"
#include "testing.h"
#include "tiny_sequence.h"

namespace semap {
namespace {

namespace fs = std::filesystem;

Pose At(double x) {
  Pose pose = Pose::Identity();
  pose.translation().x() = x;
  return pose;
}

// A KITTI sequence of two frames, with ground-truth poses 1 m apart when `poses`.
Dataset TwoFrames(const fs::path& dir, bool poses) {
  testing::WriteTinySequence(dir, 2);
  if (poses) WriteKittiPoses(dir / "poses.txt", {At(0), At(1)});
  return Dataset::Open(dir);
}

// A project whose odometry stage wrote poses 2 m apart, and whose fusion stage recorded
// `given_poses` (the dataset's poses) as told.
Project WithOdometry(const fs::path& dir, bool fusion_on_given_poses) {
  WriteKittiPoses(ProjectLayout(dir).OdometryPoses(), {At(0), At(2)});
  const nlohmann::json given = {{ProjectLayout::kGivenPosesKey, fusion_on_given_poses}};
  testing::WriteFile(ProjectLayout(dir).Manifest(),
                     nlohmann::json{{"format", "semap-project"},
                                    {"version", Project::kVersion},
                                    {"stages",
                                     {{"odometry", {{"key", "k1"}}},
                                      {"fusion", {{"key", "k2"}, {"options", given}}}}}}
                         .dump());
  return Project::Open(dir);
}

double SecondX(const std::vector<Pose>& poses) { return poses.at(1).translation().x(); }

TEST(PoseSource, EachSpellingResolvesToItsPoses) {
  testing::ScratchDir dir;
  const Dataset dataset = TwoFrames(dir / "seq", true);
  const Project odometry = WithOdometry(dir / "odometry", false);
  const Project given = WithOdometry(dir / "given", true);
  std::string described;

  EXPECT_EQ(SecondX(PoseSource{"dataset"}.Resolve(&odometry, &dataset, &described)), 1);
  EXPECT_EQ(described, "dataset");
  EXPECT_EQ(SecondX(PoseSource{"odometry"}.Resolve(&given, &dataset, &described)), 2);
  EXPECT_EQ(described, "odometry");
  // "project": the poses the stages ran on, the odometry's unless a stage took the dataset's.
  EXPECT_EQ(SecondX(PoseSource{"project"}.Resolve(&odometry, &dataset, &described)), 2);
  EXPECT_EQ(described, "odometry");
  EXPECT_EQ(SecondX(PoseSource{"project"}.Resolve(&given, &dataset, &described)), 1);
  EXPECT_EQ(described, "dataset");
  EXPECT_EQ(SecondX(PoseSource{"project"}.Resolve(nullptr, &dataset)), 1);
  // Anything else is a poses file.
  const fs::path file = dir / "mine.txt";
  WriteKittiPoses(file, {At(0), At(3)});
  EXPECT_EQ(SecondX(PoseSource{file.string()}.Resolve(nullptr, nullptr, &described)), 3);
  EXPECT_EQ(described, file.string());
}

TEST(PoseSource, MissingPosesSayWhatToRun) {
  testing::ScratchDir dir;
  const Dataset bare = TwoFrames(dir / "seq", false);
  const Project given = WithOdometry(dir / "given", true);
  EXPECT_NE(testing::ErrorOf([&] {
              PoseSource{"dataset"}.Resolve(nullptr, nullptr);
            }).find("no dataset to take poses from"),
            std::string::npos);
  EXPECT_NE(
      testing::ErrorOf([&] { PoseSource{"dataset"}.Resolve(nullptr, &bare); }).find("has no poses"),
      std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              PoseSource{"odometry"}.Resolve(nullptr, &bare);
            }).find("has no odometry output; run the odometry stage first"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              PoseSource{"project"}.Resolve(&given, &bare);
            }).find("stage fusion ran on the dataset's poses"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              PoseSource{"project"}.Resolve(nullptr, &bare);
            }).find("run the odometry stage or give a poses file"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              PoseSource{(dir / "none.txt").string()}.Resolve(nullptr, &bare);
            }).find("none.txt"),
            std::string::npos);
}

}  // namespace
}  // namespace semap
