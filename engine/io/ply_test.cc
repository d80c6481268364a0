#include "io/ply.h"

#include <gtest/gtest.h>

#include <cstring>
#include <sstream>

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
  mesh.face_quality = {0.0f, 0.1f, 1.0f};
  return mesh;
}

// `mesh` as an ASCII PLY in WritePly's property order, which the fixed-record path never reads.
std::string AsciiPly(const TriangleMesh& mesh) {
  std::ostringstream out;
  out.precision(9);  // round-trips every float
  out << "ply\nformat ascii 1.0\nelement vertex " << mesh.num_vertices()
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
         "property uchar green\nproperty uchar blue\nelement face "
      << mesh.num_faces()
      << "\nproperty list uchar int vertex_indices\nproperty uchar label\nproperty uint "
         "instance\nproperty float quality\nend_header\n";
  for (size_t v = 0; v < mesh.num_vertices(); ++v) {
    const auto& c = mesh.vertex_colors[v];
    out << mesh.vertices[v].x() << " " << mesh.vertices[v].y() << " " << mesh.vertices[v].z() << " "
        << int{c[0]} << " " << int{c[1]} << " " << int{c[2]} << "\n";
  }
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    out << "3 " << mesh.faces[f].x() << " " << mesh.faces[f].y() << " " << mesh.faces[f].z() << " "
        << int{mesh.face_labels[f]} << " " << mesh.face_instances[f] << " " << mesh.face_quality[f]
        << "\n";
  }
  return out.str();
}

// A binary little-endian PLY with float x y z vertices and the given face lists.
std::string BinaryPly(const std::vector<Eigen::Vector3f>& vertices,
                      const std::vector<std::vector<int>>& faces) {
  std::string out =
      "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(vertices.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
      std::to_string(faces.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& v : vertices) out.append(reinterpret_cast<const char*>(v.data()), 12);
  for (const auto& face : faces) {
    out.push_back(static_cast<char>(face.size()));
    out.append(reinterpret_cast<const char*>(face.data()), 4 * face.size());
  }
  return out;
}

void ExpectSameMesh(const TriangleMesh& a, const TriangleMesh& b) {
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.vertex_colors, b.vertex_colors);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.face_labels, b.face_labels);
  EXPECT_EQ(a.face_instances, b.face_instances);
  EXPECT_EQ(a.face_quality, b.face_quality);
}

TEST(Ply, MeshRoundTripsBitExactly) {
  testing::ScratchDir dir;
  const TriangleMesh mesh = TestMesh();
  WritePly(dir / "m.ply", mesh);
  const TriangleMesh back = ReadPlyMesh(dir / "m.ply");
  ExpectSameMesh(back, mesh);
  // Writing what was read gives the same bytes.
  WritePly(dir / "m2.ply", back);
  EXPECT_EQ(testing::ReadFile(dir / "m.ply"), testing::ReadFile(dir / "m2.ply"));
}

TEST(Ply, StreamedMeshEqualsTheWrittenOne) {
  testing::ScratchDir dir;
  TriangleMesh mesh = TestMesh();
  mesh.face_labels.clear();
  mesh.face_instances.clear();
  mesh.face_quality.clear();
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
  // An empty mesh (fusion with no valid depth anywhere) is a mesh, not "disk full?".
  PlyMeshStream empty(dir / "empty.ply");
  empty.Commit();
  EXPECT_EQ(ReadPlyMesh(dir / "empty.ply").num_faces(), 0U);
}

TEST(Ply, FixedRecordAndValueByValueReadersAgree) {
  testing::ScratchDir dir;
  const TriangleMesh mesh = TestMesh();
  WritePly(dir / "binary.ply", mesh);  // fixed-size records: the fast path
  testing::WriteFile(dir / "ascii.ply", AsciiPly(mesh));
  const TriangleMesh binary = ReadPlyMesh(dir / "binary.ply");
  ExpectSameMesh(binary, ReadPlyMesh(dir / "ascii.ply"));
  ExpectSameMesh(binary, mesh);
}

TEST(Ply, MeshesWithoutQualityHaveNone) {
  testing::ScratchDir dir;
  TriangleMesh mesh = TestMesh();
  mesh.face_quality.clear();
  WritePly(dir / "m.ply", mesh);
  const TriangleMesh back = ReadPlyMesh(dir / "m.ply");
  EXPECT_TRUE(back.face_quality.empty());
  EXPECT_EQ(back.face_labels, mesh.face_labels);
}

TEST(Ply, BinaryPolygonsAreFanTriangulated) {
  testing::ScratchDir dir;
  // The quad makes the records of unequal size, so the value-by-value reader takes over.
  testing::WriteFile(dir / "q.ply", BinaryPly({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                                              {{0, 1, 2, 3}, {0, 1, 2}}));
  const TriangleMesh mesh = ReadPlyMesh(dir / "q.ply");
  ASSERT_EQ(mesh.faces.size(), 3u);
  EXPECT_EQ(mesh.faces[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(mesh.faces[2], Eigen::Vector3i(0, 1, 2));
  // A quad and a segment have the size of two triangles: still not fixed records.
  testing::WriteFile(dir / "s.ply", BinaryPly({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                                              {{0, 1, 2, 3}, {0, 1}}));
  EXPECT_NE(testing::ErrorOf([&] { ReadPlyMesh(dir / "s.ply"); }).find("fewer than 3 vertices"),
            std::string::npos);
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
  testing::WriteFile(dir / "short.ply", bytes.substr(0, bytes.size() - 5));
  EXPECT_NE(testing::ErrorOf([&] { ReadPlyMesh(dir / "short.ply"); }).find("short.ply: truncated"),
            std::string::npos);
  testing::WriteFile(dir / "t.ply", "not a ply");
  EXPECT_THROW(ReadPlyMesh(dir / "t.ply"), Error);
  EXPECT_NE(
      testing::ErrorOf([&] { ReadPlyMesh(dir / "none.ply"); }).find("none.ply: file not found"),
      std::string::npos);
  // Missing vertices, by both readers.
  TriangleMesh bad = TestMesh();
  bad.faces[1] = {0, 1, 9};
  WritePly(dir / "b.ply", bad);
  EXPECT_NE(testing::ErrorOf([&] {
              ReadPlyMesh(dir / "b.ply");
            }).find("b.ply: PLY face 1 refers to a vertex that does not exist"),
            std::string::npos);
  bad.faces[1] = {0, -1, 2};
  testing::WriteFile(dir / "b.ply", AsciiPly(bad));
  EXPECT_NE(testing::ErrorOf([&] {
              ReadPlyMesh(dir / "b.ply");
            }).find("b.ply: PLY face 1 refers to a vertex that does not exist"),
            std::string::npos);
  bad = TestMesh();
  bad.face_labels.pop_back();
  EXPECT_THROW(WritePly(dir / "c.ply", bad), Error);
  bad = TestMesh();
  bad.face_quality.pop_back();
  EXPECT_THROW(WritePly(dir / "c.ply", bad), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "c.ply"));
}

// Issue 21's hostile headers: garbage counts, counts the file cannot hold (a hang before), a
// coordinate declared as a list, a NaN vertex. Each is an error naming the file and the problem.
TEST(Ply, RejectsHostileHeadersAndValues) {
  testing::ScratchDir dir;
  const auto error_of = [&](const std::string& name, const std::string& bytes) {
    testing::WriteFile(dir / name, bytes);
    return testing::ErrorOf([&] { ReadPlyMesh(dir / name); });
  };
  const std::string vertex = "property float x\nproperty float y\nproperty float z\n";
  const std::string three = "0 0 0\n1 0 0\n0 1 0\n";
  // A count with trailing garbage was read as its leading digits.
  for (const char* count : {"3abc", "3\x10", "-3", "3 4", "99999999999999999999"}) {
    const std::string e =
        error_of("count.ply", "ply\nformat ascii 1.0\nelement vertex " + std::string(count) + "\n" +
                                  vertex + "end_header\n" + three);
    EXPECT_NE(e.find("count.ply: PLY element 'vertex' has no valid count"), std::string::npos)
        << count << ": " << e;
  }
  // 9e18 records of nothing: a loop that ignored SIGTERM.
  EXPECT_NE(error_of("junk.ply",
                     "ply\nformat ascii 1.0\nelement junk 9000000000000000000\n"
                     "end_header\n")
                .find("junk.ply: PLY element 'junk' has 9000000000000000000 records but no "
                      "properties"),
            std::string::npos);
  // More records than the body can hold, binary and ASCII, refused before reading.
  EXPECT_NE(error_of("big.ply",
                     "ply\nformat binary_little_endian 1.0\nelement vertex "
                     "900000000000\n" +
                         vertex + "end_header\n" + std::string(36, '\0'))
                .find("big.ply: PLY element 'vertex' claims 900000000000 records, more than"),
            std::string::npos);
  EXPECT_NE(error_of("big.ply", "ply\nformat ascii 1.0\nelement vertex 1000\n" + vertex +
                                    "end_header\n" + three)
                .find("more than the file's 18 body bytes can hold"),
            std::string::npos);
  // x as a list was accepted.
  EXPECT_NE(error_of("list.ply",
                     "ply\nformat ascii 1.0\nelement vertex 1\nproperty list "
                     "uchar float x\nproperty float y\nproperty float z\n"
                     "end_header\n1 0 0 0\n")
                .find("list.ply: PLY property 'x' of element 'vertex' is a list"),
            std::string::npos);
  // A NaN vertex reached the mesh CRF.
  std::string nan_body(36, '\0');
  const float nan = std::nanf("");
  std::memcpy(nan_body.data() + 12, &nan, sizeof(nan));  // vertex 1's x
  EXPECT_NE(error_of("nan.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" +
                                    vertex + "end_header\n" + nan_body)
                .find("nan.ply: PLY vertex 1 is not finite"),
            std::string::npos);
  // Values their field's type cannot hold (fuzzing found the float index): converting them was
  // undefined behaviour.
  const std::string face = "element face 1\nproperty list uchar float vertex_indices\n";
  EXPECT_NE(error_of("index.ply", "ply\nformat ascii 1.0\nelement vertex 3\n" + vertex + face +
                                      "end_header\n" + three + "3 0 1 4e9\n")
                .find("index.ply: PLY vertex index value 4000000000.000000 does not fit"),
            std::string::npos);
  // A float list length of NaN passed the length check (fuzzing found it).
  std::string nan_count(36 + 4 + 12, '\0');
  std::memcpy(nan_count.data() + 36, &nan, sizeof(nan));
  EXPECT_NE(
      error_of("count.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + vertex +
                                "element face 1\nproperty list float int vertex_indices\n"
                                "end_header\n" +
                                nan_count)
          .find("count.ply: PLY list with invalid length"),
      std::string::npos);
  EXPECT_NE(error_of("colour.ply", "ply\nformat ascii 1.0\nelement vertex 1\n" + vertex +
                                       "property int red\nproperty int green\nproperty int blue\n"
                                       "end_header\n0 0 0 300 0 0\n")
                .find("colour.ply: PLY colour value 300.000000 does not fit"),
            std::string::npos);
  EXPECT_NE(error_of("far.ply",
                     "ply\nformat ascii 1.0\nelement vertex 1\nproperty double x\n"
                     "property double y\nproperty double z\nend_header\n1e300 0 0\n")
                .find("far.ply: PLY coordinate value"),
            std::string::npos);
  // The well-formed file still reads.
  testing::WriteFile(dir / "ok.ply",
                     "ply\nformat ascii 1.0\nelement vertex 3\n" + vertex + "end_header\n" + three);
  EXPECT_EQ(ReadPlyMesh(dir / "ok.ply").num_vertices(), 3u);
}

}  // namespace
}  // namespace semap
