#include "ui/workspace/mesh_lod.h"

#include <gtest/gtest.h>

namespace semap::ui {
namespace {

// A flat 100 m x 50 m grid of 2 x 400 x 200 triangles in the x-z plane (y is height).
TriangleMesh Ground() {
  TriangleMesh mesh;
  const int nx = 400, nz = 200;
  for (int j = 0; j <= nz; ++j) {
    for (int i = 0; i <= nx; ++i) mesh.vertices.emplace_back(0.25f * i, 0.0f, 0.25f * j);
  }
  for (int j = 0; j < nz; ++j) {
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 1, d = c + 1;
      mesh.faces.emplace_back(a, c, b);
      mesh.faces.emplace_back(b, c, d);
    }
  }
  return mesh;
}

TEST(MeshLodTest, BinsGiveAboutTheTargetFaceCountOnASurface) {
  const TriangleMesh mesh = Ground();
  const Eigen::Vector3i d = LodDivisions(mesh, 20'000);
  // Bin side sqrt(2 * 5000 / 20000) = 0.707 m: 142 x 71 bins, one across the flat height.
  EXPECT_EQ(d, Eigen::Vector3i(142, 1, 71));
  // Vertices of the proxy = bins; faces ~ 2 per vertex: within 5 % of the target.
  EXPECT_NEAR(2.0 * d.x() * d.z(), 20'000, 1'000);
}

TEST(MeshLodTest, DegenerateMeshesGetOneBin) {
  EXPECT_EQ(LodDivisions(TriangleMesh(), 1000), Eigen::Vector3i::Ones());
  TriangleMesh line;
  line.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  line.faces = {{0, 1, 2}};  // zero area
  EXPECT_EQ(LodDivisions(line, 1000), Eigen::Vector3i::Ones());
}

TEST(MeshLodTest, ClusteringKeepsTheShapeAndTheColours) {
  TriangleMesh mesh = Ground();
  // Per-face colours: west half red, east half blue.
  MeshColors by_face{.per_face = true, .colors = {}};
  for (const Eigen::Vector3i& f : mesh.faces) {
    by_face.colors.push_back(mesh.vertices[f[0]].x() < 50 ? Rgb{255, 0, 0} : Rgb{0, 0, 255});
  }
  const Eigen::Vector3i divisions = LodDivisions(mesh, 20'000);
  const MeshProxy proxy = ClusterMesh(mesh, by_face, divisions);
  // A regular grid of bins over a regular grid of vertices: about the target, never more than
  // the 2 faces per bin a triangulated grid of bins has.
  EXPECT_GT(proxy.mesh.num_faces(), 15'000u);
  EXPECT_LE(proxy.mesh.num_faces(), 2u * divisions.x() * divisions.z());
  ASSERT_EQ(proxy.colors.colors.size(), proxy.mesh.num_faces());
  float min_x = 1e9f, max_x = -1e9f;
  for (const Eigen::Vector3f& v : proxy.mesh.vertices) {
    EXPECT_EQ(v.y(), 0.0f);  // still flat
    min_x = std::min(min_x, v.x()), max_x = std::max(max_x, v.x());
  }
  EXPECT_LT(min_x, 0.5f);  // still spans the surface (bin means lie within half a bin)
  EXPECT_GT(max_x, 99.5f);
  for (size_t f = 0; f < proxy.mesh.num_faces(); ++f) {
    const float x = proxy.mesh.vertices[proxy.mesh.faces[f][0]].x();
    if (x < 45) {
      EXPECT_EQ(proxy.colors.colors[f], (Rgb{255, 0, 0}));
    }
    if (x > 55) {
      EXPECT_EQ(proxy.colors.colors[f], (Rgb{0, 0, 255}));
    }
  }
  // Per-vertex colours are averaged per bin.
  MeshColors by_vertex{.per_face = false,
                       .colors = std::vector<Rgb>(mesh.num_vertices(), {10, 20, 30})};
  const MeshProxy vertex_proxy = ClusterMesh(mesh, by_vertex, divisions);
  ASSERT_EQ(vertex_proxy.colors.colors.size(), vertex_proxy.mesh.num_vertices());
  EXPECT_EQ(vertex_proxy.colors.colors[7], (Rgb{10, 20, 30}));
}

}  // namespace
}  // namespace semap::ui
