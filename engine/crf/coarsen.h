#pragma once
// Coarse-to-fine starts for alpha-expansion. Restricting an energy to labellings that are
// constant on groups of nodes gives an energy over the groups that is exact on those labellings:
//
//   U_g(l)     = sum_{i in g} U_i(l)
//   w_gh       = sum of the weights of the edges between g and h (edges inside a group vanish),
//                with the same boundary costs
//   psi_c      = the same gamma_max and Q, each member g weighing the sum of its nodes' weights
//                (a clique inside one group vanishes)
//
// so E_coarse(y) = E(x) for x_i = y_group(i). Minimising the small energy first and expanding
// from its solution gives the fine solver a start that already has the large segments right.

#include <cstdint>
#include <span>
#include <vector>

#include "crf/energy.h"

namespace semap::crf {

/// The energy over `num_groups` groups, `group[i]` the group of fine node i. Throws
/// std::invalid_argument for a group map of the wrong size or a group outside [0, num_groups).
Energy CoarsenEnergy(const Energy& fine, std::span<const std::uint32_t> group, int num_groups);

/// The groups of 2x2 blocks of a width x height grid whose node of pixel (x, y) is y * width + x;
/// the coarse grid is ceil(width / 2) x ceil(height / 2), numbered the same way.
std::vector<std::uint32_t> GridBlocks(int width, int height);

}  // namespace semap::crf
