// The polynomial filter of Deen et al. (2004): particles/filter/polynomial_filter.h.
#include <gtest/gtest.h>

#include <cmath>

#include "filter/polynomial_filter.h"

using namespace bubbly::filter;

TEST(PolynomialFilter, KernelIsNormalisedAndItsIntegralMatches) {
  // h(s) = 15/(16 n) (t^4 - 2 t^2 + 1): h(0) = 15/(16 n); the cumulative at 0 is 1/2 and at n
  // is 1 (15/16 (1 - 2/3 + 1/5) = 15/16 * 8/15 = 1/2 above the midpoint)
  const double n = 0.0075;
  EXPECT_NEAR(kernel(0.0, n), 15.0 / (16.0 * n), 1e-12);
  EXPECT_DOUBLE_EQ(kernel_cumulative(0.0, n), 0.5);
  EXPECT_DOUBLE_EQ(kernel_cumulative(n, n), 1.0);
  EXPECT_DOUBLE_EQ(kernel_cumulative(-n, n), 0.0);
  // at s = n/2: 1/2 + 15/16 t (1 - 2 t^2/3 + t^4/5), t = 1/2: 15/32 (1 - 1/6 + 1/80) =
  // 15/32 * 203/240 = 0.396484375, so 0.896484375
  EXPECT_NEAR(kernel_cumulative(0.5 * n, n), 0.896484375, 1e-15);
  // Simpson on the kernel agrees with the closed form
  double sum = 0;
  const int m = 2000;
  for (int q = 0; q <= m; ++q) {
    const double s = -n + 2.0 * n * q / m;
    sum += (q == 0 || q == m ? 1 : q % 2 ? 4 : 2) * kernel(s, n);
  }
  EXPECT_NEAR(sum * (2.0 * n / m) / 3.0, 1.0, 1e-12);
}

TEST(PolynomialFilter, WeightsSumToOneEverywhereIncludingWalls) {
  const double h = 0.005, x0 = 0.0, n = 1.5 * h;
  const int cells = 30;
  int cell[kMaxCellsPerAxis];
  double w[kMaxCellsPerAxis];
  for (int q = 0; q <= 1500; ++q) {
    const double x = 0.15 * q / 1500.0;
    const int count = axis_weights(x, x0, h, cells, n, cell, w);
    double sum = 0;
    for (int c = 0; c < count; ++c) {
      EXPECT_GE(cell[c], 0);
      EXPECT_LT(cell[c], cells);
      EXPECT_GE(w[c], 0.0);
      sum += w[c];
    }
    EXPECT_NEAR(sum, 1.0, 4e-16) << "x = " << x;
  }
}

TEST(PolynomialFilter, CentredBubbleHasSymmetricHandComputedWeights) {
  // a bubble at the centre of cell 10 (x = 10.5 h) with n = 1.5 h covers cells 9, 10, 11:
  // cell 10 holds [-h/2, h/2] = 2 (H(1/3) - 1/2), H(t) - 1/2 = 15/16 t (1 - 2 t^2/3 + t^4/5);
  // t = 1/3: 15/16 * (1/3) * (1 - 2/27 + 1/405) = 0.29012345679..., so 0.58024691358
  const double h = 1.0;
  int cell[kMaxCellsPerAxis];
  double w[kMaxCellsPerAxis];
  const int count = axis_weights(10.5, 0.0, h, 30, 1.5, cell, w);
  ASSERT_EQ(count, 3);
  EXPECT_EQ(cell[0], 9);
  EXPECT_EQ(cell[1], 10);
  EXPECT_EQ(cell[2], 11);
  const double t = 1.0 / 3.0;
  const double centre = 2.0 * 15.0 / 16.0 * t * (1.0 - 2.0 * t * t / 3.0 + t * t * t * t / 5.0);
  EXPECT_NEAR(w[1], centre, 1e-15);
  EXPECT_NEAR(centre, 0.580246913580247, 1e-12);
  EXPECT_NEAR(w[0], w[2], 1e-15);
  EXPECT_NEAR(w[0], 0.5 * (1.0 - centre), 1e-15);
}

TEST(PolynomialFilter, WallFoldsTheKernelBack) {
  // a bubble on the wall (x = 0) with n = 1.5 h: the half beyond the wall is mirrored, so each
  // cell gets twice the one-sided integral: cell 0 = 2 (H(h) - H(0)), cell 1 = 2 (1 - H(h))
  const double h = 1.0, n = 1.5;
  int cell[kMaxCellsPerAxis];
  double w[kMaxCellsPerAxis];
  const int count = axis_weights(0.0, 0.0, h, 10, n, cell, w);
  ASSERT_EQ(count, 2);
  EXPECT_EQ(cell[0], 0);
  EXPECT_EQ(cell[1], 1);
  EXPECT_NEAR(w[0], 2.0 * (kernel_cumulative(1.0, n) - 0.5), 1e-15);
  EXPECT_NEAR(w[1], 2.0 * (1.0 - kernel_cumulative(1.0, n)), 1e-15);
  // on a single-cell axis (a 2D case) everything folds into that cell
  EXPECT_EQ(axis_weights(0.3, 0.0, h, 1, n, cell, w), 1);
  EXPECT_NEAR(w[0], 1.0, 1e-15);
}

TEST(PolynomialFilter, FirstMomentIsThePositionAwayFromWalls) {
  // the deposit's centroid sum_c w_c x_c (cell centres at (c + 1/2) h) stays at the bubble
  const double h = 0.005, n = 1.5 * h;
  int cell[kMaxCellsPerAxis];
  double w[kMaxCellsPerAxis];
  for (double x : {0.0312, 0.05, 0.07777, 0.1}) {
    const int count = axis_weights(x, 0.0, h, 30, n, cell, w);
    double m1 = 0;
    for (int c = 0; c < count; ++c) m1 += w[c] * (cell[c] + 0.5) * h;
    // not exact: cell-integrated weights alias the kernel onto the grid, a centroid error
    // periodic in x; measured up to 0.0018 h at n = 1.5 h, bounded here by 0.003 h
    EXPECT_NEAR(m1, x, 3e-3 * h) << x << " off by " << (m1 - x) / h << " h";
  }
}

TEST(PolynomialFilter, PeriodicAxisKeepsTheImagesUnfolded) {
  // 10 cells of 1 cm, half-width 1.5 cm: a bubble 0.4 cm from the lower end reaches cells -2..1;
  // nothing is folded, the weights are the kernel's integrals over each cell and sum to 1
  const double h = 0.01, n = 0.015, x = 0.004;
  int cell[bubbly::filter::kMaxCellsPerAxis];
  double w[bubbly::filter::kMaxCellsPerAxis];
  const int count = bubbly::filter::axis_weights(x, 0.0, h, 10, n, cell, w, true);
  ASSERT_EQ(count, 4);
  double sum = 0;
  for (int q = 0; q < count; ++q) {
    EXPECT_EQ(cell[q], q - 2);
    const double want = bubbly::filter::kernel_cumulative((cell[q] + 1) * h - x, n) -
                        bubbly::filter::kernel_cumulative(cell[q] * h - x, n);
    EXPECT_NEAR(w[q], want, 1e-15);
    sum += w[q];
  }
  EXPECT_NEAR(sum, 1.0, 1e-14);
  // the same bubble one period on: the same weights on cells shifted by the period
  int cell2[bubbly::filter::kMaxCellsPerAxis];
  double w2[bubbly::filter::kMaxCellsPerAxis];
  ASSERT_EQ(bubbly::filter::axis_weights(x + 10 * h, 0.0, h, 10, n, cell2, w2, true), count);
  for (int q = 0; q < count; ++q) {
    EXPECT_EQ(cell2[q], cell[q] + 10);
    EXPECT_NEAR(w2[q], w[q], 1e-13);
  }
}
