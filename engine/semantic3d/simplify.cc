#include "semantic3d/simplify.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Constrained_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_ratio_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace semap {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Edge = Mesh::Edge_index;
namespace SMS = CGAL::Surface_mesh_simplification;

// Lindstrom-Turk cost, refused (no cost: never collapsed) for an edge whose two ends both touch
// a constrained edge, since Constrained_placement could then keep only one of them.
struct ConstrainedCost {
  const Mesh* mesh;
  const Mesh::Property_map<Edge, bool>* constrained;
  const Mesh::Property_map<Mesh::Vertex_index, bool>* pinned;
  SMS::LindstromTurk_cost<Mesh> base;

  template <typename Profile>
  boost::optional<typename Profile::FT> operator()(
      const Profile& profile, const boost::optional<typename Profile::Point>& placement) const {
    if ((*pinned)[profile.v0()] && (*pinned)[profile.v1()]) return boost::none;
    return base(profile, placement);
  }
};

bool OnTileSeam(const Eigen::Vector3f& a, const Eigen::Vector3f& b, double tile_m) {
  if (tile_m <= 0) return false;
  const auto on = [tile_m](double x) {
    return std::abs(x - tile_m * std::round(x / tile_m)) < 1e-3;
  };
  return (on(a.x()) && on(b.x())) || (on(a.z()) && on(b.z()));
}

}  // namespace

void SimplifyOptions::Check() const {
  if (!(face_ratio > 0 && face_ratio <= 1)) {
    throw Error("simplify: the face ratio must be in (0, 1]");
  }
  if (!std::isfinite(tile_m)) throw Error("simplify: the tile side must be finite");
}

nlohmann::json SimplifySummary::ToJson() const {
  return {{"faces_before", faces_before},
          {"faces_after", faces_after},
          {"face_ratio", faces_before > 0 ? static_cast<double>(faces_after) / faces_before : 0.0},
          {"degenerate_dropped", degenerate_dropped},
          {"constrained_edges", constrained_edges},
          {"seconds", seconds}};
}

TriangleMesh SimplifyLabelledMesh(const TriangleMesh& mesh, const SimplifyOptions& options,
                                  SimplifySummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  options.Check();
  if (mesh.face_labels.size() != mesh.faces.size()) {
    throw Error("simplify: the mesh has no face labels");
  }
  const bool instances = mesh.face_instances.size() == mesh.faces.size();
  SimplifySummary s;
  s.faces_before = mesh.num_faces();

  // A polygon soup without degenerate faces, its non-manifold vertices split; polygon i
  // becomes face i of the surface mesh.
  std::vector<Point> points;
  points.reserve(mesh.num_vertices());
  for (const Eigen::Vector3f& v : mesh.vertices) points.emplace_back(v.x(), v.y(), v.z());
  std::vector<std::array<std::size_t, 3>> polygons;
  std::vector<std::size_t> source_face;
  polygons.reserve(mesh.num_faces());
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3i& t = mesh.faces[f];
    const Eigen::Vector3f& a = mesh.vertices[t[0]];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] ||
        (mesh.vertices[t[1]] - a).cross(mesh.vertices[t[2]] - a).squaredNorm() == 0) {
      ++s.degenerate_dropped;
      continue;
    }
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                        static_cast<std::size_t>(t[2])});
    source_face.push_back(f);
  }
  CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons);
  Mesh sm;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, sm);
  SEMAP_CHECK(sm.number_of_faces() == polygons.size()) << "the soup lost faces";
  auto [label, label_added] = sm.add_property_map<Mesh::Face_index, int>("f:label", 0);
  auto [instance, instance_added] = sm.add_property_map<Mesh::Face_index, uint32_t>("f:inst", 0);
  for (const Mesh::Face_index f : sm.faces()) {
    label[f] = mesh.face_labels[source_face[f.idx()]];
    if (instances) instance[f] = mesh.face_instances[source_face[f.idx()]];
  }

  // Constraints: label boundaries, borders, tile seams.
  auto [constrained, c_added] = sm.add_property_map<Edge, bool>("e:constrained", false);
  auto [pinned, p_added] = sm.add_property_map<Mesh::Vertex_index, bool>("v:pinned", false);
  for (const Edge e : sm.edges()) {
    const Mesh::Halfedge_index h = sm.halfedge(e), o = sm.opposite(h);
    bool c = sm.is_border(e);
    if (!c)
      c = label[sm.face(h)] != label[sm.face(o)] || instance[sm.face(h)] != instance[sm.face(o)];
    if (!c) {
      const Point& p = sm.point(sm.source(h));
      const Point& q = sm.point(sm.target(h));
      c = OnTileSeam(Eigen::Vector3f(p.x(), p.y(), p.z()), Eigen::Vector3f(q.x(), q.y(), q.z()),
                     options.tile_m);
    }
    if (!c) continue;
    constrained[e] = true;
    pinned[sm.source(h)] = true;
    pinned[sm.target(h)] = true;
    ++s.constrained_edges;
  }
  // The edge ratio that leaves the asked share of faces (faces and edges fall together).
  SMS::Count_ratio_stop_predicate<Mesh> stop(options.face_ratio);
  using Placement = SMS::Constrained_placement<SMS::LindstromTurk_placement<Mesh>,
                                               Mesh::Property_map<Edge, bool>>;
  SMS::edge_collapse(sm, stop,
                     CGAL::parameters::edge_is_constrained_map(constrained)
                         .get_placement(Placement(constrained))
                         .get_cost(ConstrainedCost{&sm, &constrained, &pinned, {}}));
  sm.collect_garbage();

  TriangleMesh out;
  out.vertices.reserve(sm.number_of_vertices());
  for (const Mesh::Vertex_index v : sm.vertices()) {
    const Point& p = sm.point(v);
    out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                              static_cast<float>(p.z()));
  }
  out.faces.reserve(sm.number_of_faces());
  out.face_labels.reserve(sm.number_of_faces());
  for (const Mesh::Face_index f : sm.faces()) {
    Eigen::Vector3i tri;
    int k = 0;
    for (const Mesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      tri[k++] = static_cast<int>(v.idx());
    }
    out.faces.push_back(tri);
    out.face_labels.push_back(static_cast<uint8_t>(label[f]));
    if (instances) out.face_instances.push_back(instance[f]);
  }
  s.faces_after = out.num_faces();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (summary != nullptr) *summary = s;
  return out;
}

}  // namespace semap
