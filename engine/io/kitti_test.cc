#include "io/kitti.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "testing.h"

namespace semap {
namespace {

using testing::ErrorOf;

using testing::ScratchDir;
using testing::WriteFile;

TEST(KittiCalib, RoundTripsExactly) {
  ScratchDir dir;
  KittiCalib calib;
  Mat34 p = Mat34::Random();
  p(0, 0) = 718.856 + p(0, 1);  // plausible focal lengths, random digits
  p(1, 1) = 718.856 + p(1, 0);
  calib.projections["P0"] = p;
  calib.projections["P1"] = p * 0.5;
  calib.velo_to_cam = Mat34::Random();
  WriteKittiCalib(dir / "calib.txt", calib);
  const KittiCalib back = ReadKittiCalib(dir / "calib.txt");
  ASSERT_EQ(back.projections.size(), 2u);
  // %.12e keeps 13 significant digits: 4e-11 of the 359-pixel focal length.
  EXPECT_LT((back.projections.at("P1") - p * 0.5).cwiseAbs().maxCoeff(), 1e-12 * 400);
  EXPECT_LT((*back.velo_to_cam - *calib.velo_to_cam).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(KittiCalib, RejectsMalformedLines) {
  ScratchDir dir;
  const std::string twelve = "1 0 0 0 0 1 0 0 0 0 1 0";
  WriteFile(dir / "c.txt", "P0: " + twelve + "\nP1: 1 0 0 0 0 1 0 0 0 0 1\n");
  const std::string e = ErrorOf([&] { ReadKittiCalib(dir / "c.txt"); });
  EXPECT_NE(e.find("c.txt: line 2 (P1): expected 12 numbers"), std::string::npos) << e;
  EXPECT_NE(e.find("found 11"), std::string::npos) << e;
  WriteFile(dir / "c.txt", "P0: 1 0 0 zero 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiCalib(dir / "c.txt"); }).find("'zero' is not a number"),
            std::string::npos);
  WriteFile(dir / "c.txt", "P0: 1 0 0 nan 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiCalib(dir / "c.txt"); }).find("NaN"), std::string::npos);
  WriteFile(dir / "c.txt", "");
  EXPECT_NE(ErrorOf([&] { ReadKittiCalib(dir / "c.txt"); }).find("no projection"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadKittiCalib(dir / "missing.txt"); }).find("not found"),
            std::string::npos);
  // Issue 21: implausible focal lengths were accepted (the baseline printed as 0.0000 m).
  for (const char* f : {"1e308", "1e-300", "-718"}) {
    WriteFile(dir / "c.txt", std::string("P0: ") + f + " 0 607 0 0 718 185 0 0 0 1 0\n");
    EXPECT_NE(
        ErrorOf([&] { ReadKittiCalib(dir / "c.txt"); }).find("c.txt: line 1 (P0): focal length"),
        std::string::npos)
        << f;
  }
}

TEST(KittiPoses, RoundTripAndErrors) {
  ScratchDir dir;
  std::vector<Pose> poses;
  for (int i = 0; i < 5; ++i) {
    Pose p = Pose::Identity();
    p.linear() = Eigen::AngleAxisd(0.1 * i, Vec3(0.2, 1, 0.1).normalized()).toRotationMatrix();
    p.translation() = Vec3(i, -0.1 * i, 2.0 * i);
    poses.push_back(p);
  }
  WriteKittiPoses(dir / "p.txt", poses);
  const auto back = ReadKittiPoses(dir / "p.txt");
  ASSERT_EQ(back.size(), poses.size());
  for (size_t i = 0; i < poses.size(); ++i) EXPECT_TRUE(back[i].isApprox(poses[i], 1e-11));

  WriteFile(dir / "p.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 nan 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiPoses(dir / "p.txt"); }).find("line 2: pose contains NaN"),
            std::string::npos);
  WriteFile(dir / "p.txt", "2 0 0 0 0 1 0 0 0 0 1 0\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiPoses(dir / "p.txt"); }).find("not a rotation"),
            std::string::npos);
  // Issue 21: a 1e300 m translation made a path of "inf m".
  WriteFile(dir / "p.txt", "1 0 0 0 0 1 0 0 0 0 1 1e300\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiPoses(dir / "p.txt"); }).find("line 1: translation of"),
            std::string::npos);
  WriteFile(dir / "p.txt", "1 0 0 0 0 1 0 0 0 0 1\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiPoses(dir / "p.txt"); }).find("found 11"), std::string::npos);
}

TEST(KittiPoses, RealSequence00) {
  SEMAP_REQUIRE_SHARED_DATA("kitti00-poses/00.txt");
  const auto poses = ReadKittiPoses(testing::SharedDataDir() / "kitti00-poses/00.txt");
  EXPECT_EQ(poses.size(), 4541u);
  // KITTI reports sequence 00 as 3.7 km.
  EXPECT_NEAR(PathLength(poses), 3724, 30);
  const auto times = ReadKittiTimes(testing::SharedDataDir() / "kitti00-poses/times.txt");
  EXPECT_EQ(times.size(), 4541u);
}

TEST(KittiTimes, RejectsBackwardsTime) {
  ScratchDir dir;
  WriteKittiTimes(dir / "t.txt", {0.0, 0.1, 0.25});
  EXPECT_EQ(ReadKittiTimes(dir / "t.txt"), (std::vector<double>{0.0, 0.1, 0.25}));
  WriteFile(dir / "t.txt", "0.0\n0.2\n0.1\n");
  EXPECT_NE(ErrorOf([&] { ReadKittiTimes(dir / "t.txt"); }).find("line 3: timestamps go backwards"),
            std::string::npos);
}

TEST(Velodyne, RoundTripAndTruncation) {
  ScratchDir dir;
  std::vector<Eigen::Vector4f> points = {{1, 2, 3, 0.5f}, {-4, 5.5f, 6, 0.25f}};
  WriteVelodyneScan(dir / "s.bin", points);
  EXPECT_EQ(ReadVelodyneScan(dir / "s.bin"), points);
  std::string bytes = testing::ReadFile(dir / "s.bin");
  WriteFile(dir / "s.bin", bytes.substr(0, bytes.size() - 3));
  EXPECT_NE(ErrorOf([&] { ReadVelodyneScan(dir / "s.bin"); }).find("truncated"), std::string::npos);
  WriteFile(dir / "s.bin", "");
  EXPECT_NE(ErrorOf([&] { ReadVelodyneScan(dir / "s.bin"); }).find("empty"), std::string::npos);
}

TEST(Velodyne, RealScan) {
  SEMAP_REQUIRE_SHARED_DATA("kitti-mini/velodyne/000000.bin");
  const auto scan = ReadVelodyneScan(testing::SharedDataDir() / "kitti-mini/velodyne/000000.bin");
  EXPECT_GT(scan.size(), 100000u);
  EXPECT_LT(scan.size(), 150000u);
  // An HDL-64 scan reaches ~80-120 m and the reflectance is in [0, 1].
  float max_range = 0;
  for (const auto& p : scan) {
    max_range = std::max(max_range, p.head<3>().norm());
    ASSERT_GE(p[3], 0.0f);
    ASSERT_LE(p[3], 1.0f);
  }
  EXPECT_GT(max_range, 50.0f);
  EXPECT_LT(max_range, 130.0f);
}

}  // namespace
}  // namespace semap
