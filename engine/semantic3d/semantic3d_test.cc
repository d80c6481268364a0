#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "core/error.h"
#include "io/ply.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/labelled_mesh_io.h"
#include "semantic3d/mesh_labelling.h"
#include "semantic3d/semantic3d_sequence.h"
#include "semantic3d/simplify.h"
#include "testing.h"

namespace semap {
namespace {

PinholeCamera TestCamera() {
  return {.fx = 200, .fy = 200, .cx = 79.5, .cy = 59.5, .width = 160, .height = 120};
}

// An n x n grid of vertices on the plane z = depth spanning [-half, half]^2, two triangles per
// cell; faces left of x = split take label 0, the others label 1.
TriangleMesh GridMesh(int n, double half, double depth, double split = 0) {
  TriangleMesh mesh;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      mesh.vertices.emplace_back(static_cast<float>(-half + 2 * half * i / (n - 1)),
                                 static_cast<float>(-half + 2 * half * j / (n - 1)),
                                 static_cast<float>(depth));
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i;
      mesh.faces.emplace_back(a, a + 1, a + n + 1);
      mesh.faces.emplace_back(a, a + n + 1, a + n);
    }
  }
  for (const Eigen::Vector3i& f : mesh.faces) {
    const float x =
        (mesh.vertices[f[0]].x() + mesh.vertices[f[1]].x() + mesh.vertices[f[2]].x()) / 3;
    mesh.face_labels.push_back(x < split ? 0 : 1);
  }
  return mesh;
}

Pose CamFromWorldAt(double x, double y) {
  Pose world_from_cam = Pose::Identity();
  world_from_cam.translation() = Vec3(x, y, 0);
  return world_from_cam.inverse();
}

TEST(FaceBuffer, OccluderHidesTheFaceBehind) {
  TriangleMesh mesh = GridMesh(2, 2.0, 10.0);       // faces 0, 1: far square
  const TriangleMesh near = GridMesh(2, 0.5, 5.0);  // faces 2, 3: small square in front
  mesh.Append(near);
  const FaceBufferOptions options;
  const FaceBuffer b = RenderFaceBuffer(mesh, TestCamera(), Pose::Identity(), options);
  // The centre pixel sees the near square at depth 5, a pixel at x = 1.5 m on the far plane
  // (u = 79.5 + 200 * 1.5 / 10 = 109.5) the far square at depth 10.
  EXPECT_GE(b.face.at<int>(60, 80), 2);
  EXPECT_NEAR(b.depth.at<float>(60, 80), 5.0F, 1e-4);
  EXPECT_LE(b.face.at<int>(60, 110), 1);
  EXPECT_NEAR(b.depth.at<float>(60, 110), 10.0F, 1e-3);
  // The near square covers |u - cx| < 200 * 0.5 / 5 = 20 px: no far face is seen there.
  for (int y = 45; y < 75; ++y) {
    for (int x = 65; x < 95; ++x) ASSERT_GE(b.face.at<int>(y, x), 2) << x << "," << y;
  }
  // Beyond the maximum depth nothing is drawn, and the far square no longer appears.
  FaceBufferOptions short_range;
  short_range.max_depth_m = 8;
  const FaceBuffer s = RenderFaceBuffer(mesh, TestCamera(), Pose::Identity(), short_range);
  EXPECT_EQ(s.face.at<int>(60, 110), -1);
  EXPECT_GE(s.face.at<int>(60, 80), 2);
}

TEST(FaceBuffer, ClipsTrianglesCrossingTheNearPlane) {
  // A floor triangle from behind the camera to 10 m ahead: only its part beyond the near plane
  // is drawn, at the exact plane depth.
  TriangleMesh mesh;
  mesh.vertices = {{-5, 1, -2}, {5, 1, -2}, {0, 1, 10}};
  mesh.faces = {{0, 1, 2}};
  FaceBufferOptions options;
  options.corners = true;
  const FaceBuffer b = RenderFaceBuffer(mesh, TestCamera(), Pose::Identity(), options);
  // Row v sees the floor (y = 1) at depth z = fy / (v - cy).
  const int v = 100;
  EXPECT_EQ(b.face.at<int>(v, 80), 0);
  EXPECT_NEAR(b.depth.at<float>(v, 80), 200.0 / (v - 59.5), 1e-3);
  // Far along the floor (row 82: z = 8.9 m) the apex (vertex 2) is the nearest corner.
  EXPECT_EQ(b.corner.at<uint8_t>(82, 80), 2);
}

TEST(MeshLabelling, VoteGivesTheMajorityLabelDespiteNoise) {
  // 0.3 m cells seen whole from every camera (|x| + 1.5 <= 2.4 m, the half-width in view).
  const TriangleMesh world = GridMesh(11, 1.5, 6.0, 0.3);
  const PinholeCamera camera = TestCamera();
  FaceBufferOptions options;
  options.corners = true;
  MeshLabelAccumulator acc(world, 2);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  int64_t flipped = 0, total = 0;
  for (const double x : {-0.5, -0.25, 0.0, 0.25, 0.5}) {
    const Pose cam_from_world = CamFromWorldAt(x, 0.2 * x);
    cv::Mat labels =
        ProjectFaceLabels(world, world.face_labels, camera, cam_from_world, options, 255);
    // 30 % of the pixels take the wrong label.
    for (auto it = labels.begin<uint8_t>(); it != labels.end<uint8_t>(); ++it) {
      if (*it == 255) continue;
      ++total;
      if (unit(rng) < 0.3) {
        *it = 1 - *it;
        ++flipped;
      }
    }
    acc.AddFrame(RenderFaceBuffer(world, camera, cam_from_world, options), labels, nullptr, camera,
                 "frame");
  }
  ASSERT_GT(flipped, total / 4);
  const MeshLabelling vote = LabelByVote(world, acc, 255);
  int64_t correct = 0, seen = 0;
  for (size_t f = 0; f < world.faces.size(); ++f) {
    if (vote.face_labels[f] == 255) continue;
    ++seen;
    correct += vote.face_labels[f] == world.face_labels[f];
  }
  // Faces of this grid span ~50 pixels per view over 5 views: a 30 % minority never wins.
  EXPECT_EQ(seen, static_cast<int64_t>(world.faces.size()));
  EXPECT_EQ(correct, seen);
  double confidence = 0;
  for (const float c : vote.face_confidence) confidence += c;
  EXPECT_NEAR(confidence / world.faces.size(), 0.7, 0.03);
}

// Three pixels registered to vertex 0 of a one-triangle mesh, with crafted scores and depths.
TEST(MeshLabelling, EachFusionRuleCombinesScoresAsDocumented) {
  TriangleMesh mesh;
  mesh.vertices = {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}};
  mesh.faces = {{0, 1, 2}};
  PinholeCamera camera;
  camera.fx = camera.fy = 1e6;  // rays ~ the optical axis: distance = depth
  camera.cx = 1;
  camera.cy = 0;
  camera.width = 3;
  camera.height = 1;
  FaceBuffer buffer;
  buffer.face = cv::Mat(1, 3, CV_32SC1, cv::Scalar(0));
  buffer.corner = cv::Mat(1, 3, CV_8UC1, cv::Scalar(0));
  buffer.depth = (cv::Mat_<float>(1, 3) << 1.0F, 10.0F, 10.0F);
  ClassScores scores(3, 1, 2);
  const float p[3][2] = {{0.9F, 0.1F}, {0.2F, 0.8F}, {0.3F, 0.7F}};
  for (int x = 0; x < 3; ++x) {
    scores.pixel(x, 0)[0] = p[x][0];
    scores.pixel(x, 0)[1] = p[x][1];
  }
  const cv::Mat labels = (cv::Mat_<uint8_t>(1, 3) << 0, 1, 1);
  MeshLabelAccumulator acc(mesh, 2);
  acc.AddFrame(buffer, labels, &scores, camera, "crafted");
  EXPECT_EQ(acc.observations(0), 3U);
  EXPECT_EQ(acc.observations(1), 0U);
  EXPECT_NEAR(acc.FusedScore(0, 0, ScoreFusion::kMax), 0.9F, 1e-6);
  EXPECT_NEAR(acc.FusedScore(0, 1, ScoreFusion::kMax), 0.8F, 1e-6);
  EXPECT_NEAR(acc.FusedScore(0, 0, ScoreFusion::kAverage), 1.4F / 3, 1e-6);
  EXPECT_NEAR(acc.FusedScore(0, 1, ScoreFusion::kAverage), 1.6F / 3, 1e-6);
  // Weights 1, 0.1, 0.1: (0.9 + 0.02 + 0.03) / 1.2 and (0.1 + 0.08 + 0.07) / 1.2.
  EXPECT_NEAR(acc.FusedScore(0, 0, ScoreFusion::kWeighted), 0.95F / 1.2F, 1e-5);
  EXPECT_NEAR(acc.FusedScore(0, 1, ScoreFusion::kWeighted), 0.25F / 1.2F, 1e-5);
  EXPECT_EQ(acc.votes(0, 1), 2U);
  // The unary argmin follows the fusion: max and weighted prefer 0, average prefers 1.
  MeshLabellingOptions options;
  for (const auto& [fusion, expected] :
       {std::pair{ScoreFusion::kMax, 0}, {ScoreFusion::kAverage, 1}, {ScoreFusion::kWeighted, 0}}) {
    options.fusion = fusion;
    EXPECT_EQ(BuildMeshEnergy(mesh, acc, options).UnaryArgmin()[0], expected) << ToString(fusion);
  }
}

TEST(MeshLabelling, CrfLowersTheEnergyAndRemovesIsolatedWrongLabels) {
  const TriangleMesh mesh = GridMesh(11, 1.0, 5.0, 10.0);  // every face label 0
  const PinholeCamera camera = TestCamera();
  FaceBufferOptions options;
  options.corners = true;
  const FaceBuffer buffer = RenderFaceBuffer(mesh, camera, Pose::Identity(), options);
  // Every pixel scores 0.7 for label 0, except the pixels registered to the centre vertex (60)
  // which score 0.9 for label 1: a vote (and the unary argmin) gets that vertex wrong.
  ClassScores scores(camera.width, camera.height, 2);
  cv::Mat labels(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const int f = buffer.face.at<int>(y, x);
      const bool centre = f >= 0 && mesh.faces[f][buffer.corner.at<uint8_t>(y, x)] == 60;
      scores.pixel(x, y)[0] = centre ? 0.1F : 0.7F;
      scores.pixel(x, y)[1] = centre ? 0.9F : 0.3F;
      if (centre) labels.at<uint8_t>(y, x) = 1;
    }
  }
  MeshLabelAccumulator acc(mesh, 2);
  acc.AddFrame(buffer, labels, &scores, camera, "scene");
  ASSERT_GT(acc.observations(60), 0U);
  MeshLabellingOptions crf_options;
  // Unary gap at the centre: -log 0.1 + log 0.9 = 2.2; its 6 edges (0.2 m, weight
  // exp(-0.32) * potts) must outweigh it: potts = 0.8 gives 3.5.
  crf_options.potts_weight = 0.8F;
  const crf::Energy energy = BuildMeshEnergy(mesh, acc, crf_options);
  ASSERT_EQ(energy.UnaryArgmin()[60], 1);
  const MeshLabelling crf = LabelByCrf(mesh, acc, crf_options, 255);
  EXPECT_LT(crf.crf["final_energy"].get<double>(), crf.crf["initial_energy"].get<double>());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) ASSERT_EQ(crf.vertex_labels[v], 0) << v;
  for (size_t f = 0; f < mesh.faces.size(); ++f) ASSERT_EQ(crf.face_labels[f], 0) << f;
}

TEST(MeshLabelling, ReprojectionRoundTripAgreesWithTheImages) {
  // Label the mesh from images of the world's labels (20 % noise), project it back into other
  // cameras and compare with the noise-free images.
  const TriangleMesh world = GridMesh(31, 2.0, 6.0, 0.25);
  const PinholeCamera camera = TestCamera();
  FaceBufferOptions options;
  options.corners = true;
  MeshLabelAccumulator acc(world, 2);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int k = 0; k < 6; ++k) {
    const Pose cam_from_world = CamFromWorldAt(-1.0 + 0.4 * k, 0.1 * k - 0.3);
    cv::Mat labels =
        ProjectFaceLabels(world, world.face_labels, camera, cam_from_world, options, 255);
    for (auto it = labels.begin<uint8_t>(); it != labels.end<uint8_t>(); ++it) {
      if (*it != 255 && unit(rng) < 0.2) *it = 1 - *it;
    }
    acc.AddFrame(RenderFaceBuffer(world, camera, cam_from_world, options), labels, nullptr, camera,
                 "frame");
  }
  for (const MeshLabelMethod method : {MeshLabelMethod::kVote, MeshLabelMethod::kCrf}) {
    MeshLabellingOptions labelling;
    labelling.method = method;
    const MeshLabelling result = LabelMesh(world, acc, labelling, 255);
    int64_t agree = 0, pixels = 0;
    for (const double x : {-0.7, 0.3, 0.9}) {
      const Pose cam_from_world = CamFromWorldAt(x, 0.05);
      const cv::Mat truth =
          ProjectFaceLabels(world, world.face_labels, camera, cam_from_world, options, 255);
      const cv::Mat back =
          ProjectFaceLabels(world, result.face_labels, camera, cam_from_world, options, 255);
      for (int i = 0; i < truth.rows * truth.cols; ++i) {
        if (truth.data[i] == 255) continue;
        ++pixels;
        agree += truth.data[i] == back.data[i];
      }
    }
    // Measured: vote 99.96 %, CRF 98.2 %: vertex labels move the label boundary by up to one
    // face (0.13 m here) where a face's vertices straddle it.
    const double agreement = static_cast<double>(agree) / pixels;
    EXPECT_GT(agreement, method == MeshLabelMethod::kVote ? 0.995 : 0.975) << ToString(method);
    std::printf("%s round-trip agreement %.4f\n", ToString(method).c_str(), agreement);
  }
}

TEST(LabelledMeshIo, RoundTripsFaceAndVertexLabels) {
  testing::ScratchDir dir;
  const LabelSet labels = LabelSet::Load("road13");
  const TriangleMesh mesh = GridMesh(4, 1.0, 2.0);
  std::vector<uint8_t> face_labels(mesh.faces.size()), vertex_labels(mesh.vertices.size());
  for (size_t f = 0; f < face_labels.size(); ++f) face_labels[f] = static_cast<uint8_t>(f % 13);
  face_labels[3] = labels.void_id();
  for (size_t v = 0; v < vertex_labels.size(); ++v) vertex_labels[v] = static_cast<uint8_t>(v % 7);
  const std::vector<float> confidence(mesh.faces.size(), 0.5F);
  WriteLabelledMesh(dir / "m.ply", mesh, face_labels, vertex_labels, confidence, labels);
  const LabelledMesh read = ReadLabelledMesh(dir / "m.ply", labels);
  EXPECT_EQ(read.mesh.faces, mesh.faces);
  EXPECT_EQ(read.mesh.vertices, mesh.vertices);
  EXPECT_EQ(read.mesh.face_labels, face_labels);
  EXPECT_EQ(read.mesh.face_quality, confidence);
  EXPECT_EQ(read.vertex_labels, vertex_labels);
  ASSERT_EQ(read.mesh.vertex_colors.size(), mesh.vertices.size());
  EXPECT_EQ(read.mesh.vertex_colors[1], labels.at(vertex_labels[1]).color);
  // The header names the properties MeshLab reads.
  const std::string bytes = testing::ReadFile(dir / "m.ply");
  EXPECT_NE(bytes.find("property uchar red\nproperty uchar green\nproperty uchar blue\n"
                       "property uchar label\nelement face"),
            std::string::npos);
  EXPECT_NE(bytes.find("property list uchar int vertex_indices\nproperty uchar label\n"
                       "property uchar red"),
            std::string::npos);
  EXPECT_TRUE(read.mesh.face_instances.empty());
  // Face instances, when given, round-trip too.
  std::vector<uint32_t> instances(mesh.faces.size());
  for (size_t f = 0; f < instances.size(); ++f) instances[f] = static_cast<uint32_t>(f * 977);
  WriteLabelledMesh(dir / "i.ply", mesh, face_labels, vertex_labels, confidence, labels, instances);
  EXPECT_EQ(ReadLabelledMesh(dir / "i.ply", labels).mesh.face_instances, instances);
}

TEST(Semantic3dErrors, BadInputIsReportedWithTheFile) {
  testing::ScratchDir dir;
  const LabelSet labels = LabelSet::Load("road13");
  const TriangleMesh mesh = GridMesh(3, 1.0, 2.0);
  WritePly(dir / "plain.ply", TriangleMesh{mesh.vertices, {}, mesh.faces, {}, {}});
  EXPECT_NE(testing::ErrorOf([&] {
              ReadLabelledMesh(dir / "plain.ply", labels);
            }).find("plain.ply: is not a labelled mesh"),
            std::string::npos);
  TriangleMesh bad = mesh;
  bad.face_labels.assign(mesh.faces.size(), 77);
  WritePly(dir / "bad.ply", bad);
  EXPECT_NE(testing::ErrorOf([&] {
              ReadLabelledMesh(dir / "bad.ply", labels);
            }).find("not a class of label set road13"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([&] {
              WriteLabelledMesh(dir / "x.ply", mesh, {1, 2}, {}, {}, labels);
            }).find("cannot write labelled mesh"),
            std::string::npos);

  MeshLabelAccumulator acc(mesh, 13);
  FaceBufferOptions options;
  options.corners = true;
  const FaceBuffer buffer = RenderFaceBuffer(mesh, TestCamera(), Pose::Identity(), options);
  const cv::Mat small(10, 10, CV_8UC1, cv::Scalar(0));
  EXPECT_NE(testing::ErrorOf([&] {
              acc.AddFrame(buffer, small, nullptr, TestCamera(), "f.png");
            }).find("f.png: label image"),
            std::string::npos);
  const cv::Mat right(120, 160, CV_8UC1, cv::Scalar(0));
  const ClassScores wrong(160, 120, 5);
  EXPECT_NE(testing::ErrorOf([&] {
              acc.AddFrame(buffer, right, &wrong, TestCamera(), "s.npz");
            }).find("s.npz: class scores"),
            std::string::npos);

  EXPECT_NE(testing::ErrorOf([] { ParseMeshLabelMethod("ray"); }).find("unknown method"),
            std::string::npos);
  EXPECT_NE(testing::ErrorOf([] { ParseScoreFusion("median"); }).find("unknown score fusion"),
            std::string::npos);
  MeshLabellingOptions o;
  o.potts_sigma_m = 0;
  EXPECT_NE(testing::ErrorOf([&] { o.Check(); }).find("sigma"), std::string::npos);
  FaceBufferOptions f;
  f.max_depth_m = 0.05;
  EXPECT_NE(testing::ErrorOf([&] { f.Check(); }).find("maximum depth"), std::string::npos);
}

// Simplification keeps every label's region exactly: on a planar grid split into two labels at
// x = 0, half the faces go, each label's area stays, and no face crosses the boundary.
TEST(SimplifyLabelledMesh, HalvesTheFacesAndKeepsTheLabelBoundary) {
  const TriangleMesh grid = GridMesh(41, 10.0, 5.3, 0.0);
  const auto area = [](const TriangleMesh& m, int label) {
    double sum = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) {
      if (m.face_labels[f] != label) continue;
      const Eigen::Vector3f& a = m.vertices[m.faces[f][0]];
      sum += 0.5 * (m.vertices[m.faces[f][1]] - a).cross(m.vertices[m.faces[f][2]] - a).norm();
    }
    return sum;
  };
  SimplifyOptions options;
  options.tile_m = 0;
  SimplifySummary summary;
  const TriangleMesh simple = SimplifyLabelledMesh(grid, options, &summary);
  EXPECT_EQ(summary.faces_before, grid.num_faces());
  EXPECT_LE(simple.num_faces(), grid.num_faces() * 55 / 100);
  for (int label = 0; label < 2; ++label) {
    EXPECT_NEAR(area(simple, label), area(grid, label), 1e-3) << label;
  }
  for (size_t f = 0; f < simple.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const float x = simple.vertices[simple.faces[f][k]].x();
      EXPECT_TRUE(simple.face_labels[f] == 0 ? x <= 1e-4F : x >= -1e-4F) << f;
    }
  }
  // A tile seam at x = 5 is kept too: no face crosses it.
  options.tile_m = 5;
  const TriangleMesh seamed = SimplifyLabelledMesh(grid, options);
  for (size_t f = 0; f < seamed.num_faces(); ++f) {
    int left = 0, right = 0;
    for (int k = 0; k < 3; ++k) {
      const float x = seamed.vertices[seamed.faces[f][k]].x();
      left += x < 5 - 1e-4F;
      right += x > 5 + 1e-4F;
    }
    EXPECT_FALSE(left > 0 && right > 0) << f;
  }
  TriangleMesh unlabelled = grid;
  unlabelled.face_labels.clear();
  EXPECT_THROW(SimplifyLabelledMesh(unlabelled, options), Error);
}

}  // namespace
}  // namespace semap
