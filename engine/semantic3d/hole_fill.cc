#include "semantic3d/hole_fill.h"

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>

#include <map>
#include <set>
#include <tuple>
#include <unordered_map>

#include "semantic3d/cgal_soup.h"

namespace semap {
namespace {

using Point = FaceSoup::Point;
using Mesh = CGAL::Surface_mesh<Point>;

}  // namespace

std::vector<Eigen::Vector3i> TriangulatePolyline(const TriangleMesh& mesh,
                                                 const std::vector<int>& loop) {
  std::vector<Point> polyline;
  polyline.reserve(loop.size());
  for (const int v : loop) {
    const Eigen::Vector3f& p = mesh.vertices[v];
    polyline.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<std::tuple<int, int, int>> triangles;
  CGAL::Polygon_mesh_processing::triangulate_hole_polyline(polyline, std::back_inserter(triangles));
  if (triangles.empty()) {  // CGAL found no triangulation: a fan from the first corner
    for (size_t i = 1; i + 1 < loop.size(); ++i) {
      triangles.emplace_back(0, static_cast<int>(i), static_cast<int>(i + 1));
    }
  }
  std::vector<Eigen::Vector3i> patch;
  patch.reserve(triangles.size());
  for (const auto& [a, b, c] : triangles) patch.emplace_back(loop[a], loop[b], loop[c]);
  return patch;
}

std::vector<Eigen::Vector3i> RefineAndFairHole(TriangleMesh& mesh, const std::vector<int>& loop) {
  if (loop.size() < 3) return {};
  // The faces within two rings of the hole's border: the neighbourhood the fairing bends.
  std::vector<char> ring(mesh.num_vertices(), 0), near(mesh.num_faces(), 0);
  for (const int v : loop) ring[v] = 1;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<char> next = ring;
    for (size_t f = 0; f < mesh.num_faces(); ++f) {
      const Eigen::Vector3i& t = mesh.faces[f];
      if (!ring[t[0]] && !ring[t[1]] && !ring[t[2]]) continue;
      near[f] = 1;
      next[t[0]] = next[t[1]] = next[t[2]] = 1;
    }
    ring = std::move(next);
  }
  FaceSoup soup = MakeFaceSoup(mesh, [&](size_t f) { return near[f] != 0; });
  std::vector<Point>& points = soup.points;
  std::vector<int>& global = soup.vertex;  // soup point -> mesh vertex
  std::vector<std::vector<std::size_t>>& polygons = soup.polygons;
  const std::size_t soup_points = points.size();
  CGAL::Polygon_mesh_processing::orient_polygon_soup(points, polygons);
  // Points the orientation duplicated (non-manifold vertices) stand for the same mesh vertex.
  std::map<std::tuple<double, double, double>, int> by_position;
  for (std::size_t i = 0; i < soup_points; ++i) {
    by_position.emplace(std::make_tuple(points[i].x(), points[i].y(), points[i].z()), global[i]);
  }
  for (std::size_t i = soup_points; i < points.size(); ++i) {
    global.push_back(by_position.at(std::make_tuple(points[i].x(), points[i].y(), points[i].z())));
  }
  Mesh sm;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, polygons, sm);
  // The border cycle of the hole: every vertex one of the loop's, as many as the loop has.
  const std::set<int> on_loop(loop.begin(), loop.end());
  Mesh::Halfedge_index border;
  bool found = false;
  for (const Mesh::Halfedge_index h : sm.halfedges()) {
    if (!sm.is_border(h) || !on_loop.count(global[sm.target(h).idx()])) continue;
    size_t length = 0;
    bool all_on_loop = true;
    Mesh::Halfedge_index g = h;
    do {
      all_on_loop = all_on_loop && on_loop.count(global[sm.target(g).idx()]) > 0;
      g = sm.next(g);
      ++length;
    } while (g != h && length <= loop.size());
    if (all_on_loop && g == h && length == loop.size()) {
      border = h;
      found = true;
      break;
    }
  }
  if (!found) return TriangulatePolyline(mesh, loop);
  std::vector<Mesh::Face_index> new_faces;
  std::vector<Mesh::Vertex_index> new_vertices;
  const bool faired = std::get<0>(CGAL::Polygon_mesh_processing::triangulate_refine_and_fair_hole(
      sm, border, std::back_inserter(new_faces), std::back_inserter(new_vertices)));
  (void)faired;  // a failed fairing still leaves the refined patch
  if (new_faces.empty()) return TriangulatePolyline(mesh, loop);
  std::unordered_map<std::size_t, int> added;  // new surface mesh vertex -> mesh vertex
  for (const Mesh::Vertex_index v : new_vertices) {
    const Point& p = sm.point(v);
    added[v.idx()] = static_cast<int>(mesh.vertices.size());
    mesh.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z()));
  }
  std::vector<Eigen::Vector3i> patch;
  for (const Mesh::Face_index f : new_faces) {
    Eigen::Vector3i tri;
    int k = 0;
    for (const Mesh::Vertex_index v : CGAL::vertices_around_face(sm.halfedge(f), sm)) {
      const auto it = added.find(v.idx());
      tri[k++] = it != added.end() ? it->second : global[v.idx()];
    }
    patch.push_back(tri);
  }
  return patch;
}

}  // namespace semap
