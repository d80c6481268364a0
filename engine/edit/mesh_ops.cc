#include "edit/mesh_ops.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "core/error.h"
#include "edit/label_tools.h"
#include "edit/op_json.h"
#include "io/json_fields.h"

namespace semap {
namespace {

using op_json::Fail;
using op_json::Integer;
using op_json::Number;

constexpr json::Names kKindNames{
    std::to_array<json::Named<MeshOp::Kind>>({{MeshOp::Kind::kLasso, "lasso-faces"},
                                              {MeshOp::Kind::kBrush, "brush-faces"},
                                              {MeshOp::Kind::kBox, "box-faces"},
                                              {MeshOp::Kind::kFill, "fill-faces"},
                                              {MeshOp::Kind::kPlane, "plane-faces"},
                                              {MeshOp::Kind::kInstances, "instances-faces"},
                                              {MeshOp::Kind::kUndo, "undo"},
                                              {MeshOp::Kind::kRedo, "redo"}})};

bool UsesSeed(MeshOp::Kind k) { return k == MeshOp::Kind::kFill || k == MeshOp::Kind::kPlane; }

Eigen::Vector3d Vector3(const nlohmann::json& j, const std::string& where, const char* what) {
  if (!j.is_array() || j.size() != 3) Fail(where, std::string(what) + " must be [x, y, z]");
  return {Number(j[0], where, what), Number(j[1], where, what), Number(j[2], where, what)};
}

// Breadth-first growth from `seed` through shared edges over the faces `accept` admits.
template <class Accept>
std::vector<int> Grow(const MeshTopology& topology, int seed, const Accept& accept) {
  std::vector<char> seen(topology.num_faces(), 0);
  std::vector<int> out{seed}, queue{seed};
  seen[seed] = 1;
  while (!queue.empty()) {
    const int f = queue.back();
    queue.pop_back();
    const auto [begin, end] = topology.Neighbours(f);
    for (const int* n = begin; n != end; ++n) {
      if (seen[*n] != 0 || !accept(*n)) continue;
      seen[*n] = 1;
      out.push_back(*n);
      queue.push_back(*n);
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

// The faces seen by the view's pixels in `pixels`, ascending.
std::vector<int> SeenFaces(const MeshView& view, const PixelSet& pixels) {
  std::vector<int> faces;
  faces.reserve(pixels.size() / 4);
  const int* ids = view.face_ids.ptr<int>(0);
  for (const std::int32_t p : pixels) {
    if (ids[p] >= 0) faces.push_back(ids[p]);
  }
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  return faces;
}

// Adds to `seen` (ascending) the faces too small to own a pixel: reached from the seen faces
// through shared edges, with a centroid that projects where `inside` says and is not hidden
// behind the surface the view's depth buffer holds there.
template <class Inside>
void AddSubPixelFaces(const MeshTopology& topology, const MeshView& view, const Inside& inside,
                      std::vector<int>& seen) {
  if (view.depth.empty()) return;
  const Eigen::Matrix3f r = view.cam_from_world.linear().cast<float>();
  const Eigen::Vector3f t = view.cam_from_world.translation().cast<float>();
  const PinholeCamera& c = view.camera;
  std::vector<char> taken(topology.num_faces(), 0);
  for (const int f : seen) taken[f] = 1;
  std::vector<int> queue = seen;
  while (!queue.empty()) {
    const int f = queue.back();
    queue.pop_back();
    const auto [begin, end] = topology.Neighbours(f);
    for (const int* n = begin; n != end; ++n) {
      if (taken[*n] != 0) continue;
      const Eigen::Vector3f p = r * topology.centroid(*n) + t;
      if (p.z() <= 1e-3F) continue;
      const cv::Point2d pixel(c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy);
      const int u = static_cast<int>(std::lround(pixel.x));
      const int v = static_cast<int>(std::lround(pixel.y));
      if (u < 0 || v < 0 || u >= view.depth.cols || v >= view.depth.rows || !inside(pixel)) {
        continue;
      }
      const float front = view.depth.at<float>(v, u);
      if (std::isfinite(front) && p.z() > front * 1.02F + 0.05F) continue;  // hidden
      taken[*n] = 1;
      seen.push_back(*n);
      queue.push_back(*n);
    }
  }
  std::sort(seen.begin(), seen.end());
}

// Faces whose centroid projects into the view, in front of it, and passes `inside` (pixel
// coordinates), ascending.
template <class Inside>
std::vector<int> ProjectedFaces(const MeshTopology& topology, const MeshView& view,
                                const Inside& inside) {
  const Eigen::Matrix3f r = view.cam_from_world.linear().cast<float>();
  const Eigen::Vector3f t = view.cam_from_world.translation().cast<float>();
  const PinholeCamera& c = view.camera;
  std::vector<int> faces;
  for (size_t f = 0; f < topology.num_faces(); ++f) {
    const Eigen::Vector3f p = r * topology.centroid(static_cast<int>(f)) + t;
    if (p.z() <= 1e-3F) continue;
    const double u = c.fx * p.x() / p.z() + c.cx, v = c.fy * p.y() / p.z() + c.cy;
    if (inside(cv::Point2d(u, v))) faces.push_back(static_cast<int>(f));
  }
  return faces;
}

double SegmentDistance(cv::Point2d p, cv::Point2d a, cv::Point2d b) {
  const cv::Point2d ab = b - a;
  const double len2 = ab.dot(ab);
  const double s = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const cv::Point2d d = p - (a + s * ab);
  return std::sqrt(d.dot(d));
}

// Even-odd point-in-polygon test for the "through" lasso.
bool InsidePolygon(cv::Point2d p, const std::vector<cv::Point2d>& poly) {
  bool inside = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
        p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x) {
      inside = !inside;
    }
  }
  return inside;
}

const MeshView& RequireView(const MeshView* view, const MeshOp& op) {
  if (view == nullptr || view->face_ids.type() != CV_32SC1 ||
      view->face_ids.cols != view->camera.width || view->face_ids.rows != view->camera.height) {
    throw Error(std::string(MeshOpName(op.kind)) + " needs a view with its face buffer");
  }
  return *view;
}

}  // namespace

MeshTopology::MeshTopology(const TriangleMesh& mesh) {
  const size_t n = mesh.num_faces();
  centroids_.resize(n);
  normals_.resize(n);
  // Edges as (smaller vertex, larger vertex, face), sorted so that faces sharing an edge meet.
  struct Edge {
    std::uint64_t key;
    int face;
  };
  std::vector<Edge> edges;
  edges.reserve(3 * n);
  for (size_t f = 0; f < n; ++f) {
    const Eigen::Vector3i& tri = mesh.faces[f];
    const Eigen::Vector3f& a = mesh.vertices[tri[0]];
    const Eigen::Vector3f& b = mesh.vertices[tri[1]];
    const Eigen::Vector3f& c = mesh.vertices[tri[2]];
    centroids_[f] = (a + b + c) / 3.0F;
    const Eigen::Vector3f cross = (b - a).cross(c - a);
    const float norm = cross.norm();
    normals_[f] = norm > 0 ? Eigen::Vector3f(cross / norm) : Eigen::Vector3f::Zero();
    for (int k = 0; k < 3; ++k) {
      const auto u = static_cast<std::uint32_t>(tri[k]),
                 v = static_cast<std::uint32_t>(tri[(k + 1) % 3]);
      edges.push_back({(static_cast<std::uint64_t>(std::min(u, v)) << 32) | std::max(u, v),
                       static_cast<int>(f)});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.key < y.key || (x.key == y.key && x.face < y.face);
  });
  std::vector<std::pair<int, int>> links;
  links.reserve(3 * n);
  for (size_t i = 0; i < edges.size();) {
    size_t j = i + 1;
    while (j < edges.size() && edges[j].key == edges[i].key) ++j;
    for (size_t a = i; a < j; ++a) {
      for (size_t b = a + 1; b < j; ++b) {
        if (edges[a].face == edges[b].face) continue;
        links.emplace_back(edges[a].face, edges[b].face);
        links.emplace_back(edges[b].face, edges[a].face);
      }
    }
    i = j;
  }
  std::sort(links.begin(), links.end());
  links.erase(std::unique(links.begin(), links.end()), links.end());
  offsets_.assign(n + 1, 0);
  for (const auto& [a, b] : links) ++offsets_[a + 1];
  std::partial_sum(offsets_.begin(), offsets_.end(), offsets_.begin());
  neighbours_.resize(links.size());
  for (size_t i = 0; i < links.size(); ++i) neighbours_[i] = links[i].second;
}

size_t MeshTopology::bytes() const {
  return offsets_.size() * sizeof(std::int64_t) + neighbours_.size() * sizeof(int) +
         (centroids_.size() + normals_.size()) * sizeof(Eigen::Vector3f);
}

void FacePatch::Apply(MeshAnnotation& annotation) const {
  for (size_t i = 0; i < faces.size(); ++i) {
    annotation.labels[faces[i]] = label_after[i];
    annotation.instances[faces[i]] = instance_after[i];
  }
}

void FacePatch::Revert(MeshAnnotation& annotation) const {
  for (size_t i = faces.size(); i-- > 0;) {
    annotation.labels[faces[i]] = label_before[i];
    annotation.instances[faces[i]] = instance_before[i];
  }
}

size_t FacePatch::bytes() const {
  return faces.size() * (sizeof(int) + 2 * sizeof(uint8_t) + 2 * sizeof(uint32_t));
}

FacePatch FacePatch::Merge(const FacePatch& a, const FacePatch& b) {
  FacePatch out;
  size_t i = 0, j = 0;
  const auto take = [&out](const FacePatch& p, size_t k, uint8_t label, uint32_t instance) {
    out.faces.push_back(p.faces[k]);
    out.label_before.push_back(label);
    out.instance_before.push_back(instance);
    out.label_after.push_back(p.label_after[k]);
    out.instance_after.push_back(p.instance_after[k]);
  };
  while (i < a.faces.size() || j < b.faces.size()) {
    if (j == b.faces.size() || (i < a.faces.size() && a.faces[i] < b.faces[j])) {
      take(a, i, a.label_before[i], a.instance_before[i]);
      ++i;
    } else if (i == a.faces.size() || b.faces[j] < a.faces[i]) {
      take(b, j, b.label_before[j], b.instance_before[j]);
      ++j;
    } else {  // both: before from a, after from b
      take(b, j, a.label_before[i], a.instance_before[i]);
      ++i;
      ++j;
    }
  }
  return out;
}

const char* MeshOpName(MeshOp::Kind kind) { return kKindNames.Name(kind); }

nlohmann::json MeshOp::ToJson() const {
  nlohmann::json j = {{"op", kKindNames.Name(kind)}};
  if (is_history()) return j;
  switch (kind) {
    case Kind::kLasso:
    case Kind::kBrush: {
      j["frame"] = frame;
      j["points"] = op_json::PointsJson(points);
      if (kind == Kind::kBrush) j["radius"] = radius;
      if (through) j["through"] = true;
      break;
    }
    case Kind::kBox:
      j["min"] = {min.x(), min.y(), min.z()};
      j["max"] = {max.x(), max.y(), max.z()};
      break;
    case Kind::kFill:
    case Kind::kPlane:
      if (picks_seed()) {
        j["frame"] = frame;
        j["points"] = op_json::PointsJson(points);
      } else {
        j["face"] = face;
      }
      if (kind == Kind::kPlane) {
        j["angle_deg"] = angle_deg;
        j["distance"] = distance;
      }
      break;
    default:
      break;
  }
  j["label"] = label;
  if (instance != 0) j["instance"] = instance;
  return j;
}

MeshOp MeshOp::FromJson(const nlohmann::json& j, const std::string& where) {
  MeshOp op;
  op.kind = kKindNames.Parse(op_json::OpName(j, where), where + ": unknown mesh op");
  for (const auto& [key, value] : j.items()) {
    if (key == "op") continue;
    if (key == "points") {
      op.points = op_json::Points(value, where);
    } else if (key == "frame") {
      op.frame = Integer(value, where, "frame", 0, 100'000'000);
    } else if (key == "radius") {
      op.radius = Number(value, where, "radius");
    } else if (key == "through") {
      if (!value.is_boolean()) Fail(where, "\"through\" must be true or false");
      op.through = value.get<bool>();
    } else if (key == "min") {
      op.min = Vector3(value, where, "min");
    } else if (key == "max") {
      op.max = Vector3(value, where, "max");
    } else if (key == "face") {
      op.face = Integer(value, where, "face", 0, std::int64_t{1} << 31);
    } else if (key == "angle_deg") {
      op.angle_deg = Number(value, where, "angle_deg");
    } else if (key == "distance") {
      op.distance = Number(value, where, "distance");
    } else if (key == "label") {
      op.label = Integer(value, where, "label");
    } else if (key == "instance") {
      op.instance = Integer(value, where, "instance", 0, 65535);
    } else {
      Fail(where, "unknown key \"" + key + "\"");
    }
  }
  return op;
}

void MeshOp::Check(size_t num_faces, const LabelSet& labels, const std::string& where) const {
  if (is_history()) return;
  if (!labels.IsClass(label) && !(labels.has_void() && label == labels.void_id())) {
    Fail(where, "label " + std::to_string(label) + " is not a class of " + labels.name() + " (0.." +
                    std::to_string(labels.num_classes() - 1) + ")");
  }
  if (needs_view()) {
    if (points.empty()) Fail(where, "has no points");
    if (kind == Kind::kLasso && points.size() < 3) Fail(where, "a lasso needs at least 3 points");
    if (kind == Kind::kBrush && !(radius > 0 && radius <= 1000)) {
      Fail(where, "the radius must be in (0, 1000] pixels");
    }
  }
  if (UsesSeed(kind) && !picks_seed() && (face < 0 || static_cast<size_t>(face) >= num_faces)) {
    Fail(where, face < 0 ? std::string("needs a \"face\", or a \"frame\" and one point")
                         : "face " + std::to_string(face) + " is not one of the mesh's " +
                               std::to_string(num_faces) + " faces");
  }
  if (kind == Kind::kBox && !(min.array() <= max.array()).all()) {
    Fail(where, "the box's min must not exceed its max");
  }
  if (kind == Kind::kPlane) {
    if (!(angle_deg >= 0 && angle_deg <= 90)) Fail(where, "angle_deg must be in [0, 90]");
    if (!(distance >= 0)) Fail(where, "distance must be >= 0");
  }
}

int FaceNear(const MeshView& view, cv::Point2d pixel, int radius) {
  const int u0 = static_cast<int>(std::lround(pixel.x));
  const int v0 = static_cast<int>(std::lround(pixel.y));
  int best = -1, best_d2 = radius * radius + 1;
  for (int dv = -radius; dv <= radius; ++dv) {
    for (int du = -radius; du <= radius; ++du) {
      const int u = u0 + du, v = v0 + dv, d2 = du * du + dv * dv;
      if (u < 0 || v < 0 || u >= view.face_ids.cols || v >= view.face_ids.rows || d2 >= best_d2 ||
          view.face_ids.at<int>(v, u) < 0) {
        continue;
      }
      best = view.face_ids.at<int>(v, u);
      best_d2 = d2;
    }
  }
  return best;
}

namespace {

std::vector<int> SelectFaces(const MeshTopology& topology, const MeshAnnotation& annotation,
                             const MeshOp& op, const MeshView* view) {
  switch (op.kind) {
    case MeshOp::Kind::kLasso: {
      const MeshView& v = RequireView(view, op);
      if (op.through) {
        return ProjectedFaces(topology, v,
                              [&](cv::Point2d p) { return InsidePolygon(p, op.points); });
      }
      std::vector<int> faces = SeenFaces(v, PolygonPixels(v.face_ids.size(), op.points));
      AddSubPixelFaces(
          topology, v, [&](cv::Point2d p) { return InsidePolygon(p, op.points); }, faces);
      return faces;
    }
    case MeshOp::Kind::kBrush: {
      const MeshView& v = RequireView(view, op);
      const auto near_stroke = [&](cv::Point2d p) {
        if (op.points.size() == 1)
          return SegmentDistance(p, op.points[0], op.points[0]) <= op.radius;
        for (size_t k = 0; k + 1 < op.points.size(); ++k) {
          if (SegmentDistance(p, op.points[k], op.points[k + 1]) <= op.radius) return true;
        }
        return false;
      };
      if (op.through) return ProjectedFaces(topology, v, near_stroke);
      std::vector<int> faces = SeenFaces(v, StrokePixels(v.face_ids.size(), op.points, op.radius));
      AddSubPixelFaces(topology, v, near_stroke, faces);
      return faces;
    }
    case MeshOp::Kind::kBox: {
      const Eigen::Vector3f lo = op.min.cast<float>(), hi = op.max.cast<float>();
      std::vector<int> faces;
      for (size_t f = 0; f < topology.num_faces(); ++f) {
        const Eigen::Vector3f& c = topology.centroid(static_cast<int>(f));
        if ((c.array() >= lo.array()).all() && (c.array() <= hi.array()).all()) {
          faces.push_back(static_cast<int>(f));
        }
      }
      return faces;
    }
    case MeshOp::Kind::kFill: {
      const int seed = op.picks_seed() ? FaceNear(RequireView(view, op), op.points[0]) : op.face;
      if (seed < 0) return {};
      const uint8_t seed_label = annotation.labels[seed];
      return Grow(topology, seed, [&](int f) { return annotation.labels[f] == seed_label; });
    }
    case MeshOp::Kind::kPlane: {
      const int seed = op.picks_seed() ? FaceNear(RequireView(view, op), op.points[0]) : op.face;
      if (seed < 0) return {};
      const Eigen::Vector3f n0 = topology.normal(seed);
      const Eigen::Vector3f c0 = topology.centroid(seed);
      if (n0.isZero()) return {seed};  // a degenerate seed has no plane
      // A hair under the cosine, so that 90 degrees admits perpendicular faces.
      const auto cos_tol = static_cast<float>(std::cos(op.angle_deg * M_PI / 180.0) - 1e-6);
      const auto dist = static_cast<float>(op.distance);
      return Grow(topology, seed, [&](int f) {
        return std::abs(topology.normal(f).dot(n0)) >= cos_tol &&
               std::abs(n0.dot(topology.centroid(f) - c0)) <= dist;
      });
    }
    case MeshOp::Kind::kInstances: {
      std::vector<int> faces;
      for (size_t f = 0; f < annotation.labels.size(); ++f) {
        if (annotation.labels[f] == op.label) faces.push_back(static_cast<int>(f));
      }
      return faces;
    }
    case MeshOp::Kind::kUndo:
    case MeshOp::Kind::kRedo:
      return {};
  }
  return {};
}

}  // namespace

std::vector<int> OpFaces(const MeshTopology& topology, const MeshAnnotation& annotation,
                         const MeshOp& op, const MeshView* view) {
  std::vector<int> faces = SelectFaces(topology, annotation, op, view);
  if (view != nullptr && !view->hidden.empty() &&
      (op.kind == MeshOp::Kind::kLasso || op.kind == MeshOp::Kind::kBrush)) {
    std::erase_if(faces, [&](int f) { return view->hidden[f] != 0; });
  }
  return faces;
}

FacePatch ComputeMeshEdit(const MeshTopology& topology, const MeshAnnotation& annotation,
                          const MeshOp& op, const LabelSet& labels, const MeshView* view) {
  FacePatch patch;
  if (op.is_history()) return patch;
  SEMAP_CHECK(annotation.labels.size() == topology.num_faces() &&
              annotation.instances.size() == topology.num_faces());
  const std::vector<int> faces = OpFaces(topology, annotation, op, view);
  // The label and instance each face gets.
  std::vector<uint32_t> instance_of;
  if (op.kind == MeshOp::Kind::kInstances) {
    // Components of the class, numbered from one above the largest id in use.
    uint32_t next = 1;
    for (const uint32_t id : annotation.instances) next = std::max(next, id + 1);
    std::unordered_map<int, uint32_t> component;
    component.reserve(faces.size());
    for (const int f : faces) {
      if (component.contains(f)) continue;
      const uint32_t id = next++;
      for (const int g :
           Grow(topology, f, [&](int h) { return annotation.labels[h] == op.label; })) {
        component[g] = id;
      }
    }
    instance_of.reserve(faces.size());
    for (const int f : faces) instance_of.push_back(component.at(f));
  }
  const bool countable = labels.IsClass(op.label) && labels.at(op.label).countable;
  const auto label = static_cast<uint8_t>(op.label);
  const uint32_t instance = countable ? static_cast<uint32_t>(op.instance) : 0;
  for (size_t k = 0; k < faces.size(); ++k) {
    const int f = faces[k];
    const uint32_t after = instance_of.empty() ? instance : instance_of[k];
    if (annotation.labels[f] == label && annotation.instances[f] == after) continue;
    patch.faces.push_back(f);
    patch.label_before.push_back(annotation.labels[f]);
    patch.label_after.push_back(label);
    patch.instance_before.push_back(annotation.instances[f]);
    patch.instance_after.push_back(after);
  }
  return patch;
}

}  // namespace semap
