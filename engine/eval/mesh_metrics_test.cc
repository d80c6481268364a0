#include "eval/mesh_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace semap {
namespace {

using Eigen::Vector3d;

// The triangle (0,0,0), (2,0,0), (0,2,0) in the plane z = 0.
const Vector3d kA(0, 0, 0), kB(2, 0, 0), kC(0, 2, 0);

TEST(PointTriangleDistance, EveryVoronoiRegionHasItsKnownAnswer) {
  auto d = [](const Vector3d& p) { return PointTriangleDistance(p, kA, kB, kC); };
  EXPECT_DOUBLE_EQ(d({0.5, 0.5, 3}), 3.0);                  // above the face
  EXPECT_DOUBLE_EQ(d({0.5, 0.5, -0.25}), 0.25);             // below it
  EXPECT_DOUBLE_EQ(d({-3, -4, 0}), 5.0);                    // vertex a
  EXPECT_DOUBLE_EQ(d({5, -4, 0}), 5.0);                     // vertex b: (3, -4) away
  EXPECT_DOUBLE_EQ(d({0, 5, 12}), std::sqrt(9.0 + 144.0));  // vertex c
  EXPECT_DOUBLE_EQ(d({1, -2, 0}), 2.0);                     // edge ab
  EXPECT_DOUBLE_EQ(d({-1, 1, 1}), std::sqrt(2.0));          // edge ac, 1 aside and 1 above
  // Edge bc (x + y = 2): (2, 2, 0) is sqrt(2) from its midpoint (1, 1, 0).
  EXPECT_NEAR(d({2, 2, 0}), std::sqrt(2.0), 1e-12);
  EXPECT_DOUBLE_EQ(d({1, 0, 0}), 0.0);  // on an edge
  // A degenerate triangle (a line) falls back to the nearest corner.
  EXPECT_DOUBLE_EQ(PointTriangleDistance({3, 1, 0}, kA, kB, kB), std::sqrt(2.0));
}

// A square of side 2 at z = 0 as two triangles.
TriangleMesh Square(double z = 0) {
  TriangleMesh m;
  const auto zf = static_cast<float>(z);
  m.vertices = {{0, 0, zf}, {2, 0, zf}, {2, 2, zf}, {0, 2, zf}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(MeshDistance, AgreesWithTheTrianglesAndStopsAtItsBound) {
  const TriangleMesh square = Square();
  const Eigen::AlignedBox3d region(Vector3d(-5, -5, -5), Vector3d(5, 5, 5));
  const MeshDistance distance(square, 1.0, region);
  EXPECT_NEAR(distance.Distance({1, 1, 0.5}), 0.5, 1e-6);
  EXPECT_NEAR(distance.Distance({2.9, 1, 0}), 0.9, 1e-6);    // beside the edge x = 2
  EXPECT_NEAR(distance.Distance({2.3, 2.4, 0}), 0.5, 1e-6);  // corner (2, 2): (0.3, 0.4) away
  EXPECT_EQ(distance.Distance({1, 1, 1.5}), std::numeric_limits<double>::infinity());
  EXPECT_EQ(distance.Distance({4, 4, 0}), std::numeric_limits<double>::infinity());
  // Against brute force over both triangles at random points within the bound's reach.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 3.5);
  int compared = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p(u(rng), u(rng), u(rng) - 1);
    double exact = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3i& f : square.faces) {
      exact = std::min(exact, PointTriangleDistance(p, square.vertices[f[0]].cast<double>(),
                                                    square.vertices[f[1]].cast<double>(),
                                                    square.vertices[f[2]].cast<double>()));
    }
    // (Within a millimetre of the bound either answer is right.)
    if (exact <= 0.999) {
      EXPECT_NEAR(distance.Distance(p), exact, 1e-9) << p.transpose();
      ++compared;
    } else if (exact > 1.001) {
      EXPECT_EQ(distance.Distance(p), std::numeric_limits<double>::infinity()) << p.transpose();
    }
  }
  // Measured with libstdc++'s distribution: 412 of the 2000 points are within the bound.
  EXPECT_GT(compared, 300);
}

TEST(EvaluateMesh, CountsVerticesAndSamplesWithinTheThreshold) {
  // The estimate: the square lifted by 0.05 m plus two stray vertices of a far triangle.
  TriangleMesh estimate = Square(0.05);
  estimate.vertices.push_back({10, 10, 0});
  estimate.vertices.push_back({11, 10, 0});
  estimate.vertices.push_back({10, 11, 0});
  estimate.faces.push_back({4, 5, 6});
  const TriangleMesh reference = Square(0);
  // The visible surface: a 4 x 4 grid over the reference square, plus 4 samples of a part of
  // the world the estimate lacks (x = 5, 3 m from its square).
  std::vector<Eigen::Vector3f> visible;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) visible.emplace_back(0.25F + 0.5F * i, 0.25F + 0.5F * j, 0);
  }
  for (int i = 0; i < 4; ++i) visible.emplace_back(5, 0.5F * i, 0);
  const MeshAccuracy m = EvaluateMesh(estimate, reference, visible, 0.1);
  EXPECT_EQ(m.vertices, 7);
  EXPECT_NEAR(m.accuracy_pct, 100.0 * 4 / 7, 1e-9);  // the square's 4 corners, not the far 3
  EXPECT_EQ(m.surface_samples, 20);
  EXPECT_NEAR(m.completeness_pct, 100.0 * 16 / 20, 1e-9);
  // A threshold below the 5 cm offset: nothing is within it.
  const MeshAccuracy tight = EvaluateMesh(estimate, reference, visible, 0.04);
  EXPECT_EQ(tight.accuracy_pct, 0.0);
  EXPECT_EQ(tight.completeness_pct, 0.0);
  EXPECT_TRUE(tight.bands.empty());  // no cameras given

  // By distance from a camera at the origin (x-z distance): the square is within 4 m, the
  // missing samples at x = 5 in 4-8 m, the stray triangle (x = 10, 11) in 8-12 m.
  const MeshAccuracy banded = EvaluateMesh(estimate, reference, visible, 0.1, {{0, 0, 0}});
  ASSERT_EQ(banded.bands.size(), kMeshBandEdgesM.size() - 1);
  EXPECT_EQ(banded.bands[0].vertices, 4);
  EXPECT_EQ(banded.bands[0].accuracy_pct, 100.0);
  EXPECT_EQ(banded.bands[0].surface_samples, 16);
  EXPECT_EQ(banded.bands[0].completeness_pct, 100.0);
  EXPECT_EQ(banded.bands[1].surface_samples, 4);
  EXPECT_EQ(banded.bands[1].completeness_pct, 0.0);
  EXPECT_EQ(banded.bands[2].vertices, 3);
  EXPECT_EQ(banded.bands[2].accuracy_pct, 0.0);
  EXPECT_EQ(banded.bands[3].vertices, 0);
  EXPECT_EQ(banded.accuracy_pct, m.accuracy_pct);
}

// The distance to a path is to its nearest camera, across grid cells, and none beyond the
// bound.
TEST(DistanceToPath, NearestCentreAcrossCellsAndNoneBeyondTheBound) {
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i <= 50; ++i) path.emplace_back(0, -1.65, i);  // 50 m along z
  const std::vector<Eigen::Vector3f> points = {
      {3, 5, 10.2F}, {-7.5F, 0, 25}, {0, 0, 60}, {40, 0, 20}, {0.1F, 0, -9}};
  const std::vector<float> d = DistanceToPath(points, path, 30);
  ASSERT_EQ(d.size(), 5U);
  EXPECT_NEAR(d[0], std::hypot(3.0, 0.2), 1e-5);  // the height does not count
  EXPECT_NEAR(d[1], 7.5, 1e-5);
  EXPECT_NEAR(d[2], 10, 1e-5);    // past the end of the path
  EXPECT_TRUE(std::isinf(d[3]));  // 40 m away: beyond the bound
  EXPECT_NEAR(d[4], std::hypot(0.1, 9.0), 1e-5);
}

}  // namespace
}  // namespace semap
