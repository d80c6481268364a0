#include "semantic3d/mesh_scene_edit.h"

#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "core/error.h"
#include "core/parallel.h"
#include "semantic3d/cgal_soup.h"
#include "semantic3d/face_buffer.h"
#include "semantic3d/hole_fill.h"
#include "semantic3d/semantic3d_sequence.h"

namespace semap {
namespace {

using Point = FaceSoup::Point;
using SurfaceMesh = CGAL::Surface_mesh<Point>;

std::vector<char> ClassesNamed(const LabelSet& labels, std::initializer_list<const char*> names) {
  std::vector<char> is(256, 0);
  for (const char* name : names) {
    if (const std::optional<int> id = labels.IdOf(name)) is[*id] = 1;
  }
  return is;
}

std::vector<char> VehicleClasses(const LabelSet& labels) {
  return ClassesNamed(labels, {"vehicle", "car", "truck", "bus"});
}

uint64_t EdgeKey(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b);
}

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
  Eigen::Vector3d hi = -lo;
  void Add(const Eigen::Vector3f& p) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  /// The footprint's centre on the ground (y is down: the bottom is the largest y).
  Eigen::Vector3d BottomCentre() const {
    return {(lo.x() + hi.x()) / 2, hi.y(), (lo.z() + hi.z()) / 2};
  }
};

// The faces of one instance, as a mesh of their own (vertices copied).
TriangleMesh Extract(const TriangleMesh& mesh, const std::vector<int>& faces) {
  TriangleMesh part;
  std::unordered_map<int, int> index;
  for (const int f : faces) {
    Eigen::Vector3i t;
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.faces[f][c];
      const auto [it, inserted] = index.emplace(v, static_cast<int>(part.vertices.size()));
      if (inserted) {
        part.vertices.push_back(mesh.vertices[v]);
        if (!mesh.vertex_colors.empty()) part.vertex_colors.push_back(mesh.vertex_colors[v]);
      }
      t[c] = it->second;
    }
    part.faces.push_back(t);
    part.face_labels.push_back(mesh.face_labels[f]);
    part.face_instances.push_back(mesh.face_instances[f]);
    if (!mesh.face_quality.empty()) part.face_quality.push_back(mesh.face_quality[f]);
  }
  return part;
}

// Keeps the faces not in `drop`, and the vertices still used; returns each old vertex's new
// index (-1: gone).
std::vector<int> RemoveFaces(TriangleMesh& mesh, const std::vector<char>& drop) {
  TriangleMesh kept;
  std::vector<int> index(mesh.num_vertices(), -1);
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    if (drop[f]) continue;
    Eigen::Vector3i t;
    for (int c = 0; c < 3; ++c) {
      const int v = mesh.faces[f][c];
      if (index[v] < 0) {
        index[v] = static_cast<int>(kept.vertices.size());
        kept.vertices.push_back(mesh.vertices[v]);
        if (!mesh.vertex_colors.empty()) kept.vertex_colors.push_back(mesh.vertex_colors[v]);
      }
      t[c] = index[v];
    }
    kept.faces.push_back(t);
    kept.face_labels.push_back(mesh.face_labels[f]);
    kept.face_instances.push_back(mesh.face_instances[f]);
    if (!mesh.face_quality.empty()) kept.face_quality.push_back(mesh.face_quality[f]);
  }
  mesh = std::move(kept);
  return index;
}

class SceneEditor {
 public:
  SceneEditor(TriangleMesh& mesh, const LabelSet& labels, const MeshSceneEditOptions& options)
      : mesh_(mesh),
        labels_(labels),
        options_(options),
        vehicle_(VehicleClasses(labels)),
        ground_(
            ClassesNamed(labels, {"road", "pavement", "sidewalk", "misc-vegetation", "terrain"})) {}

  uint32_t Apply(const SceneEdit& edit, size_t index, MeshSceneEditReport& report) {
    where_ = "edit " + std::to_string(index);
    if (edit.op == SceneEdit::Op::kInsert) {
      Fail(
          "insert needs a model library; a reconstructed scene has none (move, duplicate or "
          "delete its vehicles)");
    }
    const uint32_t id = edit.instance;
    std::vector<int> faces;
    for (size_t f = 0; f < mesh_.num_faces(); ++f) {
      if (mesh_.face_instances[f] == id) faces.push_back(static_cast<int>(f));
    }
    if (faces.empty()) Fail("unknown instance " + std::to_string(id) + " (semap edit-mesh --list)");
    const int label = mesh_.face_labels[faces.front()];
    if (!vehicle_[label] && !options_.any_class) {
      Fail("instance " + std::to_string(id) + " is " + labels_.at(label).name +
           ", not a vehicle (--any-class edits it)");
    }
    TriangleMesh part = Extract(mesh_, faces);
    uint32_t created = 0;
    if (edit.op == SceneEdit::Op::kDuplicate) {
      created = 1 + *std::max_element(mesh_.face_instances.begin(), mesh_.face_instances.end());
      std::fill(part.face_instances.begin(), part.face_instances.end(), created);
    } else {
      Vacate(faces, report);
      report.removed.push_back(id);
    }
    if (edit.op != SceneEdit::Op::kDelete) {
      Place(part, edit.translate, edit.rotate_deg, report);
      mesh_.Append(part);
    }
    return created;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const { throw Error(where_ + ": " + what); }

  // Removes `faces` and covers the surface they leave open.
  void Vacate(const std::vector<int>& faces, MeshSceneEditReport& report) {
    std::vector<char> drop(mesh_.num_faces(), 0);
    for (const int f : faces) drop[f] = 1;
    // The removed faces' edges, with the kept face on their other side (-1: none, -2: many).
    std::unordered_map<uint64_t, int> other;
    for (const int f : faces) {
      for (int c = 0; c < 3; ++c)
        other.emplace(EdgeKey(mesh_.faces[f][c], mesh_.faces[f][(c + 1) % 3]), -1);
    }
    for (size_t f = 0; f < mesh_.num_faces(); ++f) {
      if (drop[f]) continue;
      for (int c = 0; c < 3; ++c) {
        const auto it = other.find(EdgeKey(mesh_.faces[f][c], mesh_.faces[f][(c + 1) % 3]));
        if (it != other.end()) it->second = it->second == -1 ? static_cast<int>(f) : -2;
      }
    }
    // The new border: chains of edges with one kept face, and each chain's majority class.
    std::map<int, std::vector<int>> next;  // border vertex -> its border neighbours
    std::map<uint64_t, int> border_face;
    for (const auto& [key, f] : other) {
      if (f < 0) continue;
      const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
      next[a].push_back(b);
      next[b].push_back(a);
      border_face[key] = f;
    }
    std::set<uint64_t> walked;
    std::vector<std::pair<std::vector<int>, bool>> chains;  // vertices, closed
    const auto walk = [&](int start) {
      for (const int first : next[start]) {
        if (walked.count(EdgeKey(start, first))) continue;
        std::vector<int> chain = {start};
        int previous = start, at = first;
        walked.insert(EdgeKey(start, first));
        bool closed = false;
        while (true) {
          if (at == start) {
            closed = true;
            break;
          }
          chain.push_back(at);
          const std::vector<int>& n = next[at];
          if (n.size() != 2) break;  // an end, or a branch
          const int step = n[0] == previous ? n[1] : n[0];
          if (walked.count(EdgeKey(at, step))) break;
          walked.insert(EdgeKey(at, step));
          previous = at;
          at = step;
        }
        chains.emplace_back(std::move(chain), closed);
      }
    };
    for (const auto& [v, n] : next) {
      if (n.size() != 2) walk(v);  // open chains from their ends and branches first
    }
    for (const auto& [v, n] : next) walk(v);  // then the closed loops
    // Only the ground is covered: a chain is cut where it climbs more than kGroundBand above
    // the vehicle's bottom (up a pole, a wall or a neighbour it touched), so that no patch
    // spans from the road up to them.
    constexpr double kGroundBand = 0.5;  // metres
    double bottom = -std::numeric_limits<double>::max();
    for (const int f : faces) {
      for (int c = 0; c < 3; ++c)
        bottom = std::max<double>(bottom, mesh_.vertices[mesh_.faces[f][c]].y());
    }
    {
      std::vector<std::pair<std::vector<int>, bool>> low;
      for (auto& [chain, closed] : chains) {
        std::vector<int> run;
        bool cut = false;
        for (const int v : chain) {
          if (mesh_.vertices[v].y() >= bottom - kGroundBand) {
            run.push_back(v);
            continue;
          }
          cut = true;
          if (run.size() >= 3) low.emplace_back(run, false);
          run.clear();
        }
        if (run.size() >= 3) low.emplace_back(run, closed && !cut);
      }
      chains = std::move(low);
    }
    // The longest patch edge: the vehicle's footprint diagonal.
    Box box;
    for (const int f : faces) {
      for (int c = 0; c < 3; ++c) box.Add(mesh_.vertices[mesh_.faces[f][c]]);
    }
    const auto reach =
        static_cast<float>(std::hypot(box.hi.x() - box.lo.x(), box.hi.z() - box.lo.z()));
    std::vector<int> chain_labels;
    for (const auto& [chain, closed] : chains) {
      std::map<int, int> votes;
      for (size_t k = 0; k + 1 < chain.size() + (closed ? 1 : 0); ++k) {
        const int f = border_face.at(EdgeKey(chain[k], chain[(k + 1) % chain.size()]));
        const int label = mesh_.face_labels[f];
        if (!vehicle_[label] && labels_.IsClass(label)) ++votes[label];
      }
      int best = labels_.void_id();
      for (const auto& [label, n] : votes) {
        if (best == labels_.void_id() || n > votes[best]) best = label;
      }
      chain_labels.push_back(options_.fill_vacated ? best : labels_.void_id());
    }
    // Remove, then cover the chains, through the kept mesh's new vertex indices.
    const std::vector<int> index = RemoveFaces(mesh_, drop);
    for (size_t k = 0; k < chains.size(); ++k) {
      std::vector<int> chain;
      for (const int v : chains[k].first) chain.push_back(index[v]);
      if (chain.size() < 3) continue;
      const bool closed = chains[k].second;
      // An open chain is closed by a segment from its last vertex to its first: not across
      // more than the vehicle's footprint (a chain running off along a kerb would make a
      // sliver metres long).
      const auto length = [&](int a, int b) {
        return (mesh_.vertices[a] - mesh_.vertices[b]).norm();
      };
      if (!closed && length(chain.front(), chain.back()) > reach) continue;
      std::vector<Eigen::Vector3i> patch =
          closed ? RefineAndFairHole(mesh_, chain) : TriangulatePolyline(mesh_, chain);
      std::erase_if(patch, [&](const Eigen::Vector3i& t) {
        return std::max({length(t[0], t[1]), length(t[1], t[2]), length(t[2], t[0])}) > reach;
      });
      (closed ? report.holes_faired : report.holes_triangulated) += 1;
      if (!mesh_.vertex_colors.empty()) {
        mesh_.vertex_colors.resize(mesh_.num_vertices(), labels_.at(chain_labels[k]).color);
      }
      for (const Eigen::Vector3i& t : patch) {
        mesh_.faces.push_back(t);
        mesh_.face_labels.push_back(static_cast<uint8_t>(chain_labels[k]));
        mesh_.face_instances.push_back(0);
        if (!mesh_.face_quality.empty()) mesh_.face_quality.push_back(0);
      }
      report.patch_faces += patch.size();
    }
  }

  // Turns `part` about the vertical through its centre, moves it and puts it on the ground.
  void Place(TriangleMesh& part, const Eigen::Vector3d& translate, double rotate_deg,
             MeshSceneEditReport& report) const {
    Box box;
    for (const auto& v : part.vertices) box.Add(v);
    const Eigen::Vector3d centre = box.BottomCentre();
    const Eigen::Matrix3d turn = SceneEditYaw(rotate_deg);
    Box moved;
    for (auto& v : part.vertices) {
      v = (turn * (v.cast<double>() - centre) + centre + translate).cast<float>();
      moved.Add(v);
    }
    const Eigen::Vector3d bottom = moved.BottomCentre();
    const double ground = GroundNear(bottom);
    if (std::isnan(ground)) {
      report.warnings.push_back(where_ + ": no ground under (" + std::to_string(bottom.x()) + ", " +
                                std::to_string(bottom.z()) + "); the vehicle keeps its height");
      return;
    }
    for (auto& v : part.vertices) v.y() += static_cast<float>(ground - bottom.y());
  }

  // The height of the ground face under (x, z) nearest to `point`'s; NaN when none.
  double GroundNear(const Eigen::Vector3d& point) const {
    double best = std::numeric_limits<double>::quiet_NaN();
    for (size_t f = 0; f < mesh_.num_faces(); ++f) {
      if (!ground_[mesh_.face_labels[f]]) continue;
      const Eigen::Vector3d a = mesh_.vertices[mesh_.faces[f][0]].cast<double>();
      const Eigen::Vector3d b = mesh_.vertices[mesh_.faces[f][1]].cast<double>();
      const Eigen::Vector3d c = mesh_.vertices[mesh_.faces[f][2]].cast<double>();
      const double det = (b.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (b.z() - a.z());
      if (std::abs(det) < 1e-12) continue;
      const double l1 =
          ((point.x() - a.x()) * (c.z() - a.z()) - (c.x() - a.x()) * (point.z() - a.z())) / det;
      const double l2 =
          ((b.x() - a.x()) * (point.z() - a.z()) - (point.x() - a.x()) * (b.z() - a.z())) / det;
      if (l1 < 0 || l2 < 0 || l1 + l2 > 1) continue;
      const double y = a.y() + l1 * (b.y() - a.y()) + l2 * (c.y() - a.y());
      if (std::isnan(best) || std::abs(y - point.y()) < std::abs(best - point.y())) best = y;
    }
    return best;
  }

  TriangleMesh& mesh_;
  const LabelSet& labels_;
  MeshSceneEditOptions options_;
  std::vector<char> vehicle_, ground_;
  std::string where_;
};

}  // namespace

void MeshSceneEditOptions::Check() const {
  if (min_faces < 1) throw Error("mesh scene edit: the vehicles' minimum face count must be >= 1");
  if (!(min_extent_m >= 0 && std::isfinite(min_extent_m))) {
    throw Error("mesh scene edit: the vehicles' minimum extent must be >= 0");
  }
}

std::vector<MeshInstance> LabelMeshVehicles(TriangleMesh& mesh, const LabelSet& labels,
                                            const MeshSceneEditOptions& options) {
  options.Check();
  if (mesh.face_labels.size() != mesh.num_faces()) {
    throw Error("mesh scene edit: the mesh has no face labels");
  }
  if (mesh.face_instances.size() != mesh.num_faces())
    mesh.face_instances.assign(mesh.num_faces(), 0);
  const std::vector<char> vehicle = VehicleClasses(labels);
  // The vehicle faces without an instance, as a surface mesh: its connected components.
  FaceSoup soup = MakeFaceSoup(
      mesh, [&](size_t f) { return vehicle[mesh.face_labels[f]] && mesh.face_instances[f] == 0; });
  std::vector<Point>& points = soup.points;
  std::vector<std::vector<std::size_t>>& polygons = soup.polygons;
  const std::vector<int>& source = soup.face;  // polygon -> face
  if (!polygons.empty()) {
    CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons);
    SurfaceMesh sm;
    CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, sm);
    SEMAP_CHECK(sm.number_of_faces() == polygons.size()) << "the soup lost faces";
    auto component = sm.add_property_map<SurfaceMesh::Face_index, std::size_t>("f:cc", 0).first;
    const std::size_t count = CGAL::Polygon_mesh_processing::connected_components(sm, component);
    std::vector<std::vector<int>> members(count);
    for (const SurfaceMesh::Face_index f : sm.faces())
      members[component[f]].push_back(source[f.idx()]);
    // Ids in the order of each component's first face, after the largest in use.
    std::sort(members.begin(), members.end(),
              [](const auto& a, const auto& b) { return a.front() < b.front(); });
    uint32_t next = 1 + *std::max_element(mesh.face_instances.begin(), mesh.face_instances.end());
    for (const std::vector<int>& faces : members) {
      Box box;
      for (const int f : faces) {
        for (int c = 0; c < 3; ++c) box.Add(mesh.vertices[mesh.faces[f][c]]);
      }
      if (static_cast<int>(faces.size()) < options.min_faces ||
          (box.hi - box.lo).norm() < options.min_extent_m) {
        continue;
      }
      for (const int f : faces) mesh.face_instances[f] = next;
      ++next;
    }
  }
  return MeshInstancesOf(mesh, labels);
}

std::vector<MeshInstance> MeshInstancesOf(const TriangleMesh& mesh, const LabelSet& labels) {
  const std::vector<char> vehicle = VehicleClasses(labels);
  std::map<uint32_t, MeshInstance> instances;
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const uint32_t id = mesh.face_instances[f];
    if (id == 0) continue;
    auto [it, inserted] = instances.try_emplace(id);
    MeshInstance& m = it->second;
    if (inserted) {
      m.id = id;
      m.label = mesh.face_labels[f];
      m.vehicle = vehicle[m.label] != 0;
      m.lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
      m.hi = -m.lo;
    }
    ++m.faces;
    for (int c = 0; c < 3; ++c) {
      m.lo = m.lo.cwiseMin(mesh.vertices[mesh.faces[f][c]].cast<double>());
      m.hi = m.hi.cwiseMax(mesh.vertices[mesh.faces[f][c]].cast<double>());
    }
  }
  std::vector<MeshInstance> out;
  out.reserve(instances.size());
  for (auto& [id, m] : instances) out.push_back(m);
  return out;
}

nlohmann::json MeshSceneEditReport::ToJson() const {
  return {{"new_instances", new_instances}, {"removed", removed},
          {"holes_faired", holes_faired},   {"holes_triangulated", holes_triangulated},
          {"patch_faces", patch_faces},     {"warnings", warnings}};
}

MeshSceneEditReport ApplyMeshSceneEdits(TriangleMesh& mesh, const SceneEdits& edits,
                                        const LabelSet& labels,
                                        const MeshSceneEditOptions& options) {
  LabelMeshVehicles(mesh, labels, options);
  SceneEditor editor(mesh, labels, options);
  MeshSceneEditReport report;
  for (size_t i = 0; i < edits.edits.size(); ++i) {
    report.new_instances.push_back(editor.Apply(edits.edits[i], i, report));
  }
  return report;
}

nlohmann::json VacatedPixels::ToJson() const {
  const auto share = [this](int64_t n) {
    return vacated > 0 ? std::round(1e4 * static_cast<double>(n) / vacated) / 100 : 0.0;
  };
  return {
      {"vacated_pixels", vacated}, {"void_pct", share(void_after)}, {"filled_pct", share(filled)}};
}

VacatedPixels CountVacatedPixels(const Dataset& dataset, const std::vector<Pose>& world_from_ref,
                                 const TriangleMesh& before, const TriangleMesh& after,
                                 const std::vector<uint32_t>& instances, const LabelSet& labels,
                                 double max_depth_m) {
  if (static_cast<int>(world_from_ref.size()) != dataset.size()) {
    throw Error(dataset.root(), std::to_string(world_from_ref.size()) + " poses for " +
                                    std::to_string(dataset.size()) + " frames");
  }
  const std::set<uint32_t> edited(instances.begin(), instances.end());
  FaceBufferOptions options;
  options.max_depth_m = max_depth_m;
  const PinholeCamera& camera = dataset.rig().left;
  std::vector<int> frames(dataset.size());
  for (int i = 0; i < dataset.size(); ++i) frames[i] = i;
  std::vector<VacatedPixels> per_frame(frames.size());
  ParallelFrames(frames, NullProgress(), [&](int frame, int) {
    const Pose cam_from_world = LeftCamFromWorld(dataset, world_from_ref[frame]);
    const FaceBuffer a = RenderFaceBuffer(before, camera, cam_from_world, options);
    const FaceBuffer b = RenderFaceBuffer(after, camera, cam_from_world, options);
    VacatedPixels& count = per_frame[frame];
    for (int v = 0; v < a.face.rows; ++v) {
      for (int u = 0; u < a.face.cols; ++u) {
        const int fa = a.face.at<int>(v, u), fb = b.face.at<int>(v, u);
        if (fa < 0 || !edited.count(before.face_instances[fa])) continue;
        if (fb >= 0 && edited.count(after.face_instances[fb])) continue;  // still there
        ++count.vacated;
        const bool labelled = fb >= 0 && labels.IsClass(after.face_labels[fb]);
        ++(labelled ? count.filled : count.void_after);
      }
    }
  });
  VacatedPixels total;
  for (const VacatedPixels& c : per_frame) {
    total.vacated += c.vacated;
    total.void_after += c.void_after;
    total.filled += c.filled;
  }
  return total;
}

}  // namespace semap
