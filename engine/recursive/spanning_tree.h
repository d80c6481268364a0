#pragma once
// Euclidean minimum spanning tree of 3D points (the CRF graph of the recursive labeller):
// Prim's algorithm on the complete graph, O(n^2) time and O(n) memory, which for the few
// hundred to two thousand superpixel centroids of a frame beats building a Delaunay or k-NN
// graph first and is exact.

#include <Eigen/Core>
#include <span>
#include <utility>
#include <vector>

namespace semap {

struct TreeEdge {
  int i = 0, j = 0;
  float length = 0;  ///< Euclidean distance between the two points
};

/// The n - 1 edges of a minimum spanning tree of `points` (none for fewer than two points).
std::vector<TreeEdge> EuclideanMst(std::span<const Eigen::Vector3f> points);

}  // namespace semap
