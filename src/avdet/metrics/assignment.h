// Optimal assignment (linear sum assignment) of rows to columns.
//
// MinCostAssignment minimises the summed cost over min(rows, cols) pairs:
// every row is assigned when rows <= cols, every column when cols <= rows;
// the rest stay unassigned (-1). Costs must be finite and >= 0.
//
// The solver is dlib's max_cost_assignment (Hungarian algorithm, O(n^3)),
// which takes integer costs: each cost c becomes -llround(c * kScale), a
// fixed-point resolution of 1 / kScale = 1e-6 cost units (pixels for CD),
// and the rectangular problem is padded to a square one with zero costs.
// When one side has k items and the other more than 2k, only the union of
// each of the k items' k cheapest partners (at most k * k of them) goes to
// the solver: some optimal assignment uses no other (were an item's partner
// not among its k cheapest, one of those would be free and no dearer). So
// a few predictions against thousands of boxes cost O(k^6) at worst, not
// O(n^3); k and n both in the thousands remain O(n^3).
// The assignment is optimal for the rounded costs; its true summed cost is
// within min(rows, cols) * 1e-6 of the true optimum. Callers report sums
// and means from the real costs of the pairs, never from the rounded ones.
// So that the solver's integer sums cannot overflow, the resolution is made
// coarser when n * (largest cost) * kScale would pass 2^60 (n = the square
// size): costs beyond about 1e9 for n = 1000, far past any image.
#pragma once

#include <vector>

#include "avdet/core/matrix.h"

namespace avdet {

inline constexpr double kAssignmentCostScale = 1e6;

// Returns, for each row, the assigned column or -1.
std::vector<int> MinCostAssignment(const Matrix& cost);

}  // namespace avdet
