#include "ui/mesh_reader.h"

#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "io/ply.h"
#include "semantic3d/labelled_mesh_io.h"
#include "testing.h"

namespace semap::ui {
namespace {

using semap::testing::ErrorOf;
using semap::testing::ScratchDir;

TriangleMesh Strip(int faces) {
  TriangleMesh mesh;
  for (int i = 0; i < faces + 2; ++i) {
    mesh.vertices.emplace_back(0.5f * i, i % 2 == 0 ? 0.0f : -1.25f, 3.0f - i);
    mesh.vertex_colors.push_back({static_cast<uint8_t>(i), 7, static_cast<uint8_t>(200 - i)});
  }
  for (int i = 0; i < faces; ++i) {
    mesh.faces.emplace_back(i, i + 1, i + 2);
    mesh.face_labels.push_back(static_cast<uint8_t>(i % 5));
  }
  return mesh;
}

void ExpectSameGeometry(const TriangleMesh& a, const TriangleMesh& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.face_labels, b.face_labels);
  EXPECT_EQ(a.vertex_colors, b.vertex_colors);
}

TEST(MeshReaderTest, ReadsTheSemantic3dMeshWithItsFaceConfidence) {
  ScratchDir dir;
  const LabelSet labels = LabelSet::Load("road13");
  const TriangleMesh mesh = Strip(40);
  std::vector<float> confidence;
  for (int i = 0; i < 40; ++i) confidence.push_back(i / 39.0f);
  const std::vector<uint8_t> vertex_labels(mesh.num_vertices(), 0);
  WriteLabelledMesh(dir / "labelled_mesh.ply", mesh, mesh.face_labels, vertex_labels, confidence,
                    labels);
  const ViewerMesh read = ReadViewerMesh(dir / "labelled_mesh.ply");
  // The general reader is the reference for what it reads; the confidences round-trip bit for
  // bit (floats copied, not converted).
  ExpectSameGeometry(read.mesh, ReadPlyMesh(dir / "labelled_mesh.ply"));
  EXPECT_EQ(read.face_confidence, confidence);
}

TEST(MeshReaderTest, MeshesWithoutQualityHaveNoConfidence) {
  ScratchDir dir;
  const TriangleMesh mesh = Strip(10);
  WritePly(dir / "mesh.ply", mesh);
  const ViewerMesh read = ReadViewerMesh(dir / "mesh.ply");
  ExpectSameGeometry(read.mesh, mesh);
  EXPECT_TRUE(read.face_confidence.empty());
}

TEST(MeshReaderTest, OtherPlysGoThroughTheGeneralReader) {
  ScratchDir dir;
  // ASCII with a quad: fan-triangulated by io/ply.h.
  WriteTextFileAtomically(dir / "quad.ply",
                          "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
                          "property float y\nproperty float z\nelement face 1\n"
                          "property list uchar int vertex_indices\nend_header\n"
                          "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n");
  const ViewerMesh quad = ReadViewerMesh(dir / "quad.ply");
  EXPECT_EQ(quad.mesh.num_faces(), 2u);
  EXPECT_TRUE(quad.face_confidence.empty());
}

TEST(MeshReaderTest, RefusesTruncatedFilesAndMissingVertices) {
  ScratchDir dir;
  WritePly(dir / "mesh.ply", Strip(10));
  const std::string bytes = ReadFileBytes(dir / "mesh.ply");
  WriteTextFileAtomically(dir / "short.ply", bytes.substr(0, bytes.size() - 5));
  EXPECT_NE(ErrorOf([&] { ReadViewerMesh(dir / "short.ply"); }).find("short.ply"),
            std::string::npos);
  TriangleMesh bad = Strip(10);
  bad.faces[4] = {0, 1, 99};
  WritePly(dir / "bad.ply", bad);
  EXPECT_NE(ErrorOf([&] { ReadViewerMesh(dir / "bad.ply"); }).find("face 4"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadViewerMesh(dir / "none.ply"); }).find("not found"),
            std::string::npos);
}

}  // namespace
}  // namespace semap::ui
