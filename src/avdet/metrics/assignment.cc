#include "avdet/metrics/assignment.h"

#include <dlib/optimization/max_cost_assignment.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace avdet {
namespace {

std::vector<int> Solve(const Matrix& cost);

// Rows (k) far fewer than columns: some optimal assignment gives each row
// one of its k cheapest columns (were row r's column not among them, one of
// them would be free and no dearer), so only the union of those columns,
// at most k * k, goes to the square solver.
std::vector<int> SolveOnCandidates(const Matrix& cost) {
  const size_t k = cost.rows(), n = cost.cols();
  std::vector<char> candidate(n, 0);
  std::vector<size_t> order(n);
  for (size_t r = 0; r < k; ++r) {
    for (size_t c = 0; c < n; ++c) order[c] = c;
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                      [&](size_t a, size_t b) { return cost(r, a) < cost(r, b) || (cost(r, a) == cost(r, b) && a < b); });
    for (size_t j = 0; j < k; ++j) candidate[order[j]] = 1;
  }
  std::vector<size_t> columns;
  for (size_t c = 0; c < n; ++c) {
    if (candidate[c]) columns.push_back(c);
  }
  Matrix sub(k, columns.size());
  for (size_t r = 0; r < k; ++r) {
    for (size_t j = 0; j < columns.size(); ++j) sub(r, j) = cost(r, columns[j]);
  }
  std::vector<int> row_to_col = Solve(sub);
  for (int& c : row_to_col) {
    if (c >= 0) c = static_cast<int>(columns[static_cast<size_t>(c)]);
  }
  return row_to_col;
}

}  // namespace

std::vector<int> MinCostAssignment(const Matrix& cost) {
  for (size_t r = 0; r < cost.rows(); ++r) {
    for (size_t c = 0; c < cost.cols(); ++c) {
      if (!std::isfinite(cost(r, c)) || cost(r, c) < 0) {
        throw std::invalid_argument("MinCostAssignment: costs must be finite and >= 0");
      }
    }
  }
  const size_t rows = cost.rows(), cols = cost.cols();
  if (rows >= 2 && cols > 2 * rows) return SolveOnCandidates(cost);
  if (cols >= 1 && rows > 2 * cols) {  // the same, transposed
    Matrix t(cols, rows);
    for (size_t r = 0; r < rows; ++r) {
      for (size_t c = 0; c < cols; ++c) t(c, r) = cost(r, c);
    }
    const std::vector<int> col_to_row = cols == 1 ? Solve(t) : SolveOnCandidates(t);
    std::vector<int> row_to_col(rows, -1);
    for (size_t c = 0; c < cols; ++c) {
      if (col_to_row[c] >= 0) row_to_col[static_cast<size_t>(col_to_row[c])] = static_cast<int>(c);
    }
    return row_to_col;
  }
  return Solve(cost);
}

namespace {

std::vector<int> Solve(const Matrix& cost) {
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
    for (long c = 0; c < cols; ++c) largest = std::max(largest, cost(r, c));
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

}  // namespace
}  // namespace avdet
