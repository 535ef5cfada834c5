// MinCostAssignment against brute force over all permutations, up to 7 x 7.
#include "avdet/metrics/assignment.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <numeric>
#include <random>

namespace avdet {
namespace {

// The minimum summed cost over all one-to-one assignments of min(r, c) pairs.
double BruteForceMinimum(const Matrix& cost) {
  const bool transpose = cost.rows() > cost.cols();
  const size_t small = transpose ? cost.cols() : cost.rows();
  const size_t large = transpose ? cost.rows() : cost.cols();
  std::vector<size_t> perm(large);
  std::iota(perm.begin(), perm.end(), size_t{0});
  double best = std::numeric_limits<double>::infinity();
  do {
    double sum = 0;
    for (size_t i = 0; i < small; ++i) sum += transpose ? cost(perm[i], i) : cost(i, perm[i]);
    best = std::min(best, sum);
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

double AssignedCost(const Matrix& cost, const std::vector<int>& assignment) {
  double sum = 0;
  for (size_t r = 0; r < assignment.size(); ++r) {
    if (assignment[r] >= 0) sum += cost(r, static_cast<size_t>(assignment[r]));
  }
  return sum;
}

TEST(MinCostAssignment, HandExample) {
  // Greedy takes (0,0)=1 then (1,1)=10: 11; the optimum is (0,1)+(1,0) = 2+3 = 5.
  Matrix cost(2, 2);
  cost(0, 0) = 1;
  cost(0, 1) = 2;
  cost(1, 0) = 3;
  cost(1, 1) = 10;
  const std::vector<int> a = MinCostAssignment(cost);
  EXPECT_EQ(a, (std::vector<int>{1, 0}));
}

TEST(MinCostAssignment, RectangularLeavesRowsUnassigned) {
  Matrix cost(3, 1);
  cost(0, 0) = 5;
  cost(1, 0) = 1;
  cost(2, 0) = 3;
  EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{-1, 0, -1}));
}

TEST(MinCostAssignment, EmptyMatrix) {
  EXPECT_TRUE(MinCostAssignment(Matrix(0, 3)).empty());
  EXPECT_EQ(MinCostAssignment(Matrix(2, 0)), (std::vector<int>{-1, -1}));
}

TEST(MinCostAssignment, RejectsNegativeCosts) {
  Matrix cost(2, 2, 1.0);
  cost(1, 1) = -1.0;
  EXPECT_THROW(MinCostAssignment(cost), std::invalid_argument);
}

TEST(MinCostAssignment, HugeCostsCoarsenTheResolutionInsteadOfOverflowing) {
  // The hand example scaled by 1e120 (found by coco_gt_fuzzer at 2.4e113):
  // fixed-point costs at 1e-6 would overflow 64 bits.
  for (const double scale : {1.0, 1e9, 1e15, 1e120, 1e300}) {
    Matrix cost(2, 2);
    cost(0, 0) = 1 * scale;
    cost(0, 1) = 2 * scale;
    cost(1, 0) = 3 * scale;
    cost(1, 1) = 10 * scale;
    EXPECT_EQ(MinCostAssignment(cost), (std::vector<int>{1, 0})) << scale;
  }
  Matrix wide(3, 3, 0.0);
  wide(0, 0) = std::numeric_limits<double>::max();
  EXPECT_EQ(MinCostAssignment(wide)[0], 1);
}

TEST(MinCostAssignment, MatchesBruteForceUpToSevenBySeven) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uniform(0.0, 1300.0);
  for (size_t rows = 1; rows <= 7; ++rows) {
    for (size_t cols = 1; cols <= 7; ++cols) {
      for (int trial = 0; trial < 4; ++trial) {
        Matrix cost(rows, cols);
        for (size_t r = 0; r < rows; ++r) {
          for (size_t c = 0; c < cols; ++c) {
            // Every other trial with many ties (integer costs 0..3).
            cost(r, c) = trial % 2 ? std::floor(uniform(rng) / 400.0) : uniform(rng);
          }
        }
        const std::vector<int> a = MinCostAssignment(cost);
        // Each row at most once, each column at most once, min(r, c) pairs.
        std::vector<int> used(cols, 0);
        size_t pairs = 0;
        for (int c : a) {
          if (c < 0) continue;
          ++pairs;
          ASSERT_EQ(used[static_cast<size_t>(c)]++, 0);
        }
        ASSERT_EQ(pairs, std::min(rows, cols));
        // Optimal up to the fixed-point resolution (1e-6 per pair).
        EXPECT_NEAR(AssignedCost(cost, a), BruteForceMinimum(cost),
                    static_cast<double>(pairs) * 1e-6)
            << rows << " x " << cols << " trial " << trial;
      }
    }
  }
}

}  // namespace
}  // namespace avdet
