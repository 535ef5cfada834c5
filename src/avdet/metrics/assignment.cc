#include "avdet/metrics/assignment.h"

#include <dlib/optimization/max_cost_assignment.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace avdet {

std::vector<int> MinCostAssignment(const Matrix& cost) {
  const long rows = static_cast<long>(cost.rows());
  const long cols = static_cast<long>(cost.cols());
  std::vector<int> row_to_col(cost.rows(), -1);
  if (rows == 0 || cols == 0) return row_to_col;
  if (rows == 1) {  // the common case of one prediction: no solver needed
    long best = 0;
    for (long c = 1; c < cols; ++c) {
      if (cost(0, c) < cost(0, best)) best = c;
    }
    row_to_col[0] = static_cast<int>(best);
    return row_to_col;
  }
  const long n = std::max(rows, cols);
  double largest = 0;
  for (long r = 0; r < rows; ++r) {
    for (long c = 0; c < cols; ++c) {
      const double value = cost(r, c);
      if (!std::isfinite(value) || value < 0) {
        throw std::invalid_argument("MinCostAssignment: costs must be finite and >= 0");
      }
      largest = std::max(largest, value);
    }
  }
  // Every partial sum of the solver stays below 2^60.
  constexpr double kLimit = 1152921504606846976.0;  // 2^60
  const double scale = largest * kAssignmentCostScale * static_cast<double>(n) < kLimit
                           ? kAssignmentCostScale
                           : kLimit / static_cast<double>(n) / largest;
  dlib::matrix<long long> profit(n, n);
  profit = 0;
  for (long r = 0; r < rows; ++r) {
    for (long c = 0; c < cols; ++c) profit(r, c) = -std::llround(cost(r, c) * scale);
  }
  const std::vector<long> assignment = dlib::max_cost_assignment(profit);
  for (long r = 0; r < rows; ++r) {
    if (assignment[r] < cols) row_to_col[r] = static_cast<int>(assignment[r]);
  }
  return row_to_col;
}

}  // namespace avdet
