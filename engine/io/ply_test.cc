#include "io/ply.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "testing.h"

namespace semap {
namespace {

TriangleMesh TestMesh() {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.5f}};
  mesh.vertex_colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {7, 8, 9}};
  mesh.faces = {{0, 1, 2}, {0, 2, 3}, {1, 2, 3}};
  mesh.face_labels = {3, 7, 12};
  mesh.face_instances = {0, 42, 70000};
  return mesh;
}

TEST(Ply, MeshRoundTripsBitExactly) {
  testing::ScratchDir dir;
  const TriangleMesh mesh = TestMesh();
  WritePly(dir / "m.ply", mesh);
  const TriangleMesh back = ReadPlyMesh(dir / "m.ply");
  EXPECT_EQ(back.vertices, mesh.vertices);
  EXPECT_EQ(back.vertex_colors, mesh.vertex_colors);
  EXPECT_EQ(back.faces, mesh.faces);
  EXPECT_EQ(back.face_labels, mesh.face_labels);
  EXPECT_EQ(back.face_instances, mesh.face_instances);
  // Writing what was read gives the same bytes.
  WritePly(dir / "m2.ply", back);
  EXPECT_EQ(testing::ReadFile(dir / "m.ply"), testing::ReadFile(dir / "m2.ply"));
}

TEST(Ply, StreamedMeshEqualsTheWrittenOne) {
  testing::ScratchDir dir;
  TriangleMesh mesh = TestMesh();
  mesh.face_labels.clear();
  mesh.face_instances.clear();
  {
    PlyMeshStream abandoned(dir / "a.ply");
    abandoned.AddVertex({1, 2, 3}, {4, 5, 6});
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path()));  // nothing left without Commit()
  PlyMeshStream stream(dir / "s.ply");
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    stream.AddVertex(mesh.vertices[v], mesh.vertex_colors[v]);
  }
  for (const auto& f : mesh.faces) stream.AddFace(f);
  stream.Commit();
  WritePly(dir / "w.ply", mesh);
  EXPECT_EQ(testing::ReadFile(dir / "s.ply"), testing::ReadFile(dir / "w.ply"));
}

TEST(Ply, PointCloudRoundTrip) {
  testing::ScratchDir dir;
  PointCloud cloud;
  cloud.points = {{1, 2, 3}, {4, 5, 6}};
  cloud.colors = {{1, 2, 3}, {250, 251, 252}};
  cloud.labels = {0, 9};
  WritePly(dir / "c.ply", cloud);
  const PointCloud back = ReadPlyPointCloud(dir / "c.ply");
  EXPECT_EQ(back.points, cloud.points);
  EXPECT_EQ(back.colors, cloud.colors);
  EXPECT_EQ(back.labels, cloud.labels);
}

TEST(Ply, ReadsAsciiWithQuads) {
  testing::ScratchDir dir;
  testing::WriteFile(dir / "a.ply",
                     "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float "
                     "y\nproperty float z\nelement face 1\nproperty list uchar int "
                     "vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const TriangleMesh mesh = ReadPlyMesh(dir / "a.ply");
  ASSERT_EQ(mesh.faces.size(), 2u);
  EXPECT_EQ(mesh.faces[1], Eigen::Vector3i(0, 2, 3));
}

TEST(Ply, RejectsTruncatedAndBrokenFiles) {
  testing::ScratchDir dir;
  WritePly(dir / "m.ply", TestMesh());
  const std::string bytes = testing::ReadFile(dir / "m.ply");
  testing::WriteFile(dir / "t.ply", bytes.substr(0, bytes.size() - 5));
  EXPECT_THROW(ReadPlyMesh(dir / "t.ply"), Error);
  testing::WriteFile(dir / "t.ply", "not a ply");
  EXPECT_THROW(ReadPlyMesh(dir / "t.ply"), Error);
  TriangleMesh bad = TestMesh();
  bad.faces[0] = {0, 1, 9};
  WritePly(dir / "b.ply", bad);
  try {
    ReadPlyMesh(dir / "b.ply");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("face 0 refers to a vertex that does not exist"),
              std::string::npos);
  }
  bad = TestMesh();
  bad.face_labels.pop_back();
  EXPECT_THROW(WritePly(dir / "c.ply", bad), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "c.ply"));
}

}  // namespace
}  // namespace semap
