#include "edit/mesh_ops.h"

#include <gtest/gtest.h>

#include <random>

#include "core/error.h"
#include "core/label_set.h"

namespace semap {
namespace {

// A floor of n x n unit squares in the plane y = 0 (world x right, y down, z forward), with a
// wall of n x n squares standing on its far edge (z = n, x in [0, n], y from 0 up to -n) that
// shares the floor's edge vertices, and a separate 1 m cube floating above the floor.
struct Scene {
  TriangleMesh mesh;
  int floor_faces = 0, wall_faces = 0, cube_faces = 0;
};

Scene MakeScene(int n) {
  Scene s;
  TriangleMesh& m = s.mesh;
  const auto quad = [&](int a, int b, int c, int d) {
    m.faces.emplace_back(a, b, c);
    m.faces.emplace_back(a, c, d);
  };
  const auto floor_vertex = [&](int x, int z) { return x + z * (n + 1); };
  for (int z = 0; z <= n; ++z) {
    for (int x = 0; x <= n; ++x) m.vertices.emplace_back(x, 0, z);
  }
  for (int z = 0; z < n; ++z) {
    for (int x = 0; x < n; ++x) {
      quad(floor_vertex(x, z), floor_vertex(x + 1, z), floor_vertex(x + 1, z + 1),
           floor_vertex(x, z + 1));
    }
  }
  s.floor_faces = static_cast<int>(m.faces.size());
  // Wall rows above the floor's far edge; row 0 is the floor's vertices at z = n.
  const int wall0 = static_cast<int>(m.vertices.size());
  const auto wall_vertex = [&](int x, int h) {
    return h == 0 ? floor_vertex(x, n) : wall0 + x + (h - 1) * (n + 1);
  };
  for (int h = 1; h <= n; ++h) {
    for (int x = 0; x <= n; ++x) m.vertices.emplace_back(x, -h, n);
  }
  for (int h = 0; h < n; ++h) {
    for (int x = 0; x < n; ++x) {
      quad(wall_vertex(x, h), wall_vertex(x + 1, h), wall_vertex(x + 1, h + 1),
           wall_vertex(x, h + 1));
    }
  }
  s.wall_faces = static_cast<int>(m.faces.size()) - s.floor_faces;
  // The cube: x, z in [2, 3], y in [-2, -1].
  const int c0 = static_cast<int>(m.vertices.size());
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(2 + (i & 1), -1 - ((i >> 1) & 1), 2 + ((i >> 2) & 1));
  }
  quad(c0 + 0, c0 + 1, c0 + 3, c0 + 2);
  quad(c0 + 4, c0 + 6, c0 + 7, c0 + 5);
  quad(c0 + 0, c0 + 4, c0 + 5, c0 + 1);
  quad(c0 + 2, c0 + 3, c0 + 7, c0 + 6);
  quad(c0 + 0, c0 + 2, c0 + 6, c0 + 4);
  quad(c0 + 1, c0 + 5, c0 + 7, c0 + 3);
  s.cube_faces = 12;
  return s;
}

MeshAnnotation Unlabelled(const TriangleMesh& mesh, uint8_t void_id) {
  return {std::vector<uint8_t>(mesh.num_faces(), void_id),
          std::vector<uint32_t>(mesh.num_faces(), 0)};
}

const LabelSet& Road13() {
  static const LabelSet labels = LabelSet::Load("road13");
  return labels;
}

TEST(MeshTopology, NeighboursShareAnEdge) {
  const Scene s = MakeScene(4);
  const MeshTopology topology(s.mesh);
  ASSERT_EQ(topology.num_faces(), s.mesh.num_faces());
  // A floor face in the middle has three neighbours (its quad's twin and two across edges).
  for (size_t f = 0; f < topology.num_faces(); ++f) {
    const auto [begin, end] = topology.Neighbours(static_cast<int>(f));
    EXPECT_GE(end - begin, 1) << f;
    EXPECT_LE(end - begin, 3) << f;
  }
  EXPECT_NEAR(std::abs(topology.normal(0).y()), 1.0F, 1e-6F);
}

TEST(MeshOps, FillTakesTheConnectedFacesOfOneLabel) {
  const Scene s = MakeScene(6);
  const MeshTopology topology(s.mesh);
  const uint8_t void_id = Road13().void_id();
  MeshAnnotation a = Unlabelled(s.mesh, void_id);
  // Everything void: a fill from the floor takes floor and wall (connected), not the cube.
  MeshOp op;
  op.kind = MeshOp::Kind::kFill;
  op.face = 0;
  op.label = 0;
  FacePatch p = ComputeMeshEdit(topology, a, op, Road13(), nullptr);
  EXPECT_EQ(static_cast<int>(p.faces.size()), s.floor_faces + s.wall_faces);
  p.Apply(a);
  // The wall relabelled (box), then a fill of the floor's label stops at the wall.
  MeshOp box;
  box.kind = MeshOp::Kind::kBox;
  box.min = {-1, -10, 5.5};
  box.max = {10, -0.01, 7};
  box.label = 1;
  const FacePatch wall = ComputeMeshEdit(topology, a, box, Road13(), nullptr);
  EXPECT_EQ(static_cast<int>(wall.faces.size()), s.wall_faces);
  wall.Apply(a);
  op.label = 4;
  EXPECT_EQ(static_cast<int>(ComputeMeshEdit(topology, a, op, Road13(), nullptr).faces.size()),
            s.floor_faces);
}

TEST(MeshOps, PlaneGrowStaysOnThePlane) {
  const Scene s = MakeScene(6);
  const MeshTopology topology(s.mesh);
  const MeshAnnotation a = Unlabelled(s.mesh, Road13().void_id());
  MeshOp op;
  op.kind = MeshOp::Kind::kPlane;
  op.face = 5;
  op.label = 0;
  EXPECT_EQ(static_cast<int>(OpFaces(topology, a, op, nullptr).size()), s.floor_faces);
  op.face = s.floor_faces + 3;  // a wall face: the wall only
  EXPECT_EQ(static_cast<int>(OpFaces(topology, a, op, nullptr).size()), s.wall_faces);
  // A tolerance of 90 degrees and a large distance walks onto the wall too.
  op.angle_deg = 90;
  op.distance = 100;
  EXPECT_EQ(static_cast<int>(OpFaces(topology, a, op, nullptr).size()),
            s.floor_faces + s.wall_faces);
}

TEST(MeshOps, LassoAndBrushTakeTheSeenFacesOrEveryFaceThrough) {
  const Scene s = MakeScene(6);
  const MeshTopology topology(s.mesh);
  const MeshAnnotation a = Unlabelled(s.mesh, Road13().void_id());
  // A camera 10 m above the floor's centre looking straight down (the world's y is down: the
  // camera's z is world +y, its x world x, its y world -z).
  MeshView view;
  view.camera = {.fx = 100, .fy = 100, .cx = 49.5, .cy = 49.5, .width = 100, .height = 100};
  Pose world_from_cam = Pose::Identity();
  world_from_cam.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  world_from_cam.translation() = Eigen::Vector3d(3, -10, 3);
  view.cam_from_world = world_from_cam.inverse();
  // A hand-made face buffer: pixel (u, v) sees face u % 7 + 7 * (v % 5) (faces 0..34).
  view.face_ids = cv::Mat(100, 100, CV_32SC1);
  for (int v = 0; v < 100; ++v) {
    for (int u = 0; u < 100; ++u) view.face_ids.at<int>(v, u) = u % 7 + 7 * (v % 5);
  }
  MeshOp lasso;
  lasso.kind = MeshOp::Kind::kLasso;
  lasso.points = {{0, 0}, {3, 0}, {3, 2}, {0, 2}};  // pixels x < 3, y < 2
  lasso.label = 2;
  EXPECT_EQ(OpFaces(topology, a, lasso, &view), (std::vector<int>{0, 1, 2, 7, 8, 9}));
  MeshOp brush;
  brush.kind = MeshOp::Kind::kBrush;
  brush.points = {{50, 50}};
  brush.radius = 0.5;  // the one pixel (50, 50): face 50 % 7 + 7 * 0 = 1
  EXPECT_EQ(OpFaces(topology, a, brush, &view), (std::vector<int>{1}));
  // Through: every face whose centroid projects inside, hidden or not. The whole image covers
  // x, z in [-2, 8] at the floor's 10 m: the floor and the cube (above it) are all in.
  lasso.through = true;
  lasso.points = {{-0.5, -0.5}, {99.5, -0.5}, {99.5, 99.5}, {-0.5, 99.5}};
  const std::vector<int> all = OpFaces(topology, a, lasso, &view);
  const auto count = [](const std::vector<int>& faces, int lo, int hi) {
    return std::count_if(faces.begin(), faces.end(), [&](int f) { return f >= lo && f < hi; });
  };
  const int cube0 = s.floor_faces + s.wall_faces;
  EXPECT_EQ(count(all, 0, s.floor_faces), s.floor_faces);
  EXPECT_EQ(count(all, cube0, cube0 + s.cube_faces), s.cube_faces);
  // A lasso around the cube's image (x, z in [2, 3] at 8-9 m: pixels 37-62) takes all of its
  // faces, hidden ones included, and the floor faces under it.
  lasso.points = {{30, 30}, {70, 30}, {70, 70}, {30, 70}};
  const std::vector<int> under = OpFaces(topology, a, lasso, &view);
  EXPECT_EQ(count(under, cube0, cube0 + s.cube_faces), s.cube_faces);
  EXPECT_GT(count(under, 0, s.floor_faces), 0);
  EXPECT_LT(count(under, 0, s.floor_faces), s.floor_faces / 2);
  EXPECT_THROW(OpFaces(topology, a, brush, nullptr), Error);
}

TEST(MeshOps, InstancesNumberTheComponents) {
  Scene s = MakeScene(4);
  // A second cube, shifted: two separate vehicle components.
  TriangleMesh second;
  second.vertices.assign(s.mesh.vertices.end() - 8, s.mesh.vertices.end());
  for (auto& v : second.vertices) v.x() += 3;
  second.faces.assign(s.mesh.faces.end() - 12, s.mesh.faces.end());
  const int shift = static_cast<int>(s.mesh.vertices.size()) - 8;
  for (auto& f : second.faces) f.array() -= shift;
  s.mesh.Append(second);
  const MeshTopology topology(s.mesh);
  MeshAnnotation a = Unlabelled(s.mesh, Road13().void_id());
  const int vehicle = *Road13().IdOf("vehicle");
  const int first_cube = s.floor_faces + s.wall_faces;
  for (size_t f = first_cube; f < s.mesh.num_faces(); ++f) a.labels[f] = vehicle;
  a.instances[0] = 7;  // an id in use elsewhere
  MeshOp op;
  op.kind = MeshOp::Kind::kInstances;
  op.label = vehicle;
  const FacePatch p = ComputeMeshEdit(topology, a, op, Road13(), nullptr);
  ASSERT_EQ(p.faces.size(), 24U);
  p.Apply(a);
  EXPECT_EQ(a.instances[first_cube], 8U);
  EXPECT_EQ(a.instances[first_cube + 12], 9U);
  for (int k = 0; k < 12; ++k) {
    EXPECT_EQ(a.instances[first_cube + k], 8U);
    EXPECT_EQ(a.instances[first_cube + 12 + k], 9U);
  }
}

// Random edits applied, merged and reverted: undoing every patch restores the start, and the
// merge of consecutive patches equals applying them one after the other.
TEST(FacePatch, MergeApplyAndRevertRoundTrip) {
  const Scene s = MakeScene(8);
  const MeshTopology topology(s.mesh);
  const MeshAnnotation start = Unlabelled(s.mesh, Road13().void_id());
  MeshAnnotation a = start;
  std::mt19937 rng(3);
  std::vector<FacePatch> patches;
  FacePatch merged;
  for (int i = 0; i < 40; ++i) {
    MeshOp op;
    op.kind = i % 2 == 0 ? MeshOp::Kind::kBox : MeshOp::Kind::kFill;
    op.label = static_cast<int>(rng() % 12);
    op.instance = static_cast<int>(rng() % 3);
    op.face = static_cast<int>(rng() % s.mesh.num_faces());
    const double x = rng() % 8, z = rng() % 8;
    op.min = {x, -9, z};
    op.max = {x + 2, 1, z + 3};
    patches.push_back(ComputeMeshEdit(topology, a, op, Road13(), nullptr));
    patches.back().Apply(a);
    merged = FacePatch::Merge(merged, patches.back());
  }
  MeshAnnotation b = start;
  merged.Apply(b);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.instances, b.instances);
  merged.Revert(b);
  EXPECT_EQ(b.labels, start.labels);
  for (auto it = patches.rbegin(); it != patches.rend(); ++it) it->Revert(a);
  EXPECT_EQ(a.labels, start.labels);
  EXPECT_EQ(a.instances, start.instances);
}

TEST(MeshOp, JsonRoundTripAndErrors) {
  const std::vector<std::string> scripts = {
      R"({"op": "lasso-faces", "frame": 3, "points": [[1, 2], [30, 2], [30, 40]], "label": 2})",
      R"({"op": "brush-faces", "frame": 0, "points": [[5, 5]], "radius": 4, "through": true, "label": 1, "instance": 3})",
      R"({"op": "box-faces", "min": [0, -3, 1], "max": [2, 0, 4], "label": 2})",
      R"({"op": "fill-faces", "face": 12, "label": 0})",
      R"({"op": "plane-faces", "face": 4, "angle_deg": 10, "distance": 0.1, "label": 0})",
      R"({"op": "fill-faces", "frame": 2, "points": [[100, 50]], "label": 0})",
      R"({"op": "instances-faces", "label": 2})",
      R"({"op": "undo"})"};
  for (const std::string& text : scripts) {
    const MeshOp op = MeshOp::FromJson(nlohmann::json::parse(text), "test");
    EXPECT_EQ(MeshOp::FromJson(op.ToJson(), "again").ToJson(), op.ToJson()) << text;
    EXPECT_NO_THROW(op.Check(100, Road13(), "test")) << text;
  }
  const auto error = [](const std::string& text, size_t faces = 100) {
    try {
      MeshOp::FromJson(nlohmann::json::parse(text), "ops.json: mesh op 2")
          .Check(faces, Road13(), "ops.json: mesh op 2");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(R"({"op": "paint-faces"})").find("unknown mesh op"), std::string::npos);
  EXPECT_NE(
      error(R"({"op": "fill-faces", "face": 100, "label": 0})").find("not one of the mesh's 100"),
      std::string::npos);
  EXPECT_NE(error(R"({"op": "fill-faces", "face": 1, "label": 40})").find("label 40"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "box-faces", "min": [1, 1, 1], "max": [0, 2, 2], "label": 0})")
                .find("min must not exceed"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "lasso-faces", "frame": 0, "points": [[1, 2], [3, 4]], "label": 0})")
                .find("at least 3"),
            std::string::npos);
  EXPECT_NE(error(R"({"op": "fill-faces", "label": 0})").find("needs a \"face\""), std::string::npos);
  EXPECT_NE(error(R"({"op": "fill-faces", "face": 1, "colour": 3})").find("unknown key"),
            std::string::npos);
  EXPECT_NE(
      error(R"({"op": "plane-faces", "face": 1, "angle_deg": 120, "label": 0})").find("angle_deg"),
      std::string::npos);
}

}  // namespace
}  // namespace semap
