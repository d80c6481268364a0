#pragma once
// Internal to semantic3d (CGAL stays out of its public headers): a subset of a TriangleMesh's
// faces as a CGAL polygon soup, with the way back to the mesh's vertices and faces.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cstddef>
#include <unordered_map>
#include <vector>

#include "core/mesh.h"

namespace semap {

struct FaceSoup {
  using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  std::vector<int> vertex;  ///< per point, the mesh vertex it is
  std::vector<int> face;    ///< per polygon, the mesh face it is
};

/// The faces f of `mesh` with keep(f), but those with a repeated vertex index.
template <class Keep>
FaceSoup MakeFaceSoup(const TriangleMesh& mesh, const Keep& keep) {
  FaceSoup soup;
  std::unordered_map<int, std::size_t> local;
  for (size_t f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3i& t = mesh.faces[f];
    if (!keep(f) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
    std::vector<std::size_t> polygon;
    for (int c = 0; c < 3; ++c) {
      const auto [it, inserted] = local.emplace(t[c], soup.points.size());
      if (inserted) {
        const Eigen::Vector3f& p = mesh.vertices[t[c]];
        soup.points.emplace_back(p.x(), p.y(), p.z());
        soup.vertex.push_back(t[c]);
      }
      polygon.push_back(it->second);
    }
    soup.polygons.push_back(std::move(polygon));
    soup.face.push_back(static_cast<int>(f));
  }
  return soup;
}

}  // namespace semap
