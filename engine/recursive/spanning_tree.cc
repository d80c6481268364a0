#include "recursive/spanning_tree.h"

#include <cmath>
#include <limits>

namespace semap {

std::vector<TreeEdge> EuclideanMst(std::span<const Eigen::Vector3f> points) {
  const int n = static_cast<int>(points.size());
  std::vector<TreeEdge> edges;
  if (n < 2) return edges;
  edges.reserve(n - 1);
  // Structure of arrays so that the inner distance loop vectorises.
  std::vector<float> x(n), y(n), z(n), best(n, std::numeric_limits<float>::max());
  std::vector<int> parent(n, 0), order(n);
  for (int i = 0; i < n; ++i) {
    x[i] = points[i].x();
    y[i] = points[i].y();
    z[i] = points[i].z();
    order[i] = i;
  }
  // order[0 .. remaining) are the points not yet in the tree; the last one added is `current`.
  int remaining = n - 1;
  int current = 0;
  order[0] = n - 1;
  order[n - 1] = 0;
  while (remaining > 0) {
    const float cx = x[current], cy = y[current], cz = z[current];
    int best_slot = 0;
    float best_value = std::numeric_limits<float>::max();
    for (int s = 0; s < remaining; ++s) {
      const int p = order[s];
      const float dx = x[p] - cx, dy = y[p] - cy, dz = z[p] - cz;
      const float d = dx * dx + dy * dy + dz * dz;
      if (d < best[p]) {
        best[p] = d;
        parent[p] = current;
      }
      if (best[p] < best_value) {
        best_value = best[p];
        best_slot = s;
      }
    }
    current = order[best_slot];
    order[best_slot] = order[--remaining];
    edges.push_back({parent[current], current, std::sqrt(best_value)});
  }
  return edges;
}

}  // namespace semap
