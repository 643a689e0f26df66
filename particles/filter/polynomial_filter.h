// The polynomial filter of Deen et al. (2004) that maps bubbles to grid cells and back (seed
// §3.2): a bubble at x spreads over the cells with weights that are the integrals of the
// 4th-order kernel
//   h(s) = 15 / (16 n) [ (s/n)^4 - 2 (s/n)^2 + 1 ],   |s| <= n  (n: the half-width),
// over each cell, one axis at a time (the 3D weight is the product). The integrals of a
// polynomial are exact, so the weights of one bubble sum to 1 up to round-off wherever it sits:
// gas volume and momentum are conserved. Next to a wall the part of the kernel beyond it is
// folded back (reflected) onto the cells inside. Free of LAMMPS and MPI, unit-tested.
#pragma once

#include <algorithm>
#include <cmath>

namespace bubbly::filter {

// the kernel's integral from -infinity to s: 0 below -n, 1 above n
inline double kernel_cumulative(double s, double n) {
  const double t = s / n;
  if (t <= -1.0) return 0.0;
  if (t >= 1.0) return 1.0;
  const double t2 = t * t;
  return 0.5 + 15.0 / 16.0 * t * (1.0 + t2 * (-2.0 / 3.0 + t2 / 5.0));
}

// the kernel itself (for tests)
inline double kernel(double s, double n) {
  const double t = s / n;
  return std::fabs(t) >= 1.0 ? 0.0 : 15.0 / (16.0 * n) * (t * t * t * t - 2.0 * t * t + 1.0);
}

constexpr int kMaxCellsPerAxis = 32;

// Weights along one axis with cells [0, ncells) of width h from x0, walls at both ends: fills
// cell[] and weight[] (distinct cells, ascending) and returns their count. The half-width must
// satisfy n <= (kMaxCellsPerAxis / 2 - 1) h. On a periodic axis nothing is folded: the cells
// beyond an end keep their indices (-1, ncells, ...), images the caller maps onto the grid.
inline int axis_weights(double x, double x0, double h, int ncells, double n, int cell[],
                        double weight[], bool periodic = false) {
  const int first = int(std::floor((x - n - x0) / h));
  const int last = int(std::floor((x + n - x0) / h));
  if ((periodic || (first >= 0 && last < ncells)) && last - first < kMaxCellsPerAxis) {
    // nothing to fold (most bubbles): each cell takes one difference, the same as below
    int count = 0;
    double below = kernel_cumulative(x0 + first * h - x, n);
    for (int m = first; m <= last; ++m) {
      const double above = kernel_cumulative(x0 + (m + 1) * h - x, n);
      const double w = std::max(0.0, above - below);
      below = above;
      if (w == 0.0) continue;
      cell[count] = m;
      weight[count] = w;
      ++count;
    }
    return count;
  }
  double folded[kMaxCellsPerAxis];
  int lo = ncells, hi = -1;
  // fold the virtual cells beyond a wall back in, as often as needed (a thin axis)
  auto fold = [ncells, periodic](int m) {
    while (!periodic && (m < 0 || m >= ncells)) m = m < 0 ? -1 - m : 2 * ncells - 1 - m;
    return m;
  };
  const int span = std::min(last, first + kMaxCellsPerAxis - 1);
  for (int m = first; m <= span; ++m) lo = std::min(lo, fold(m)), hi = std::max(hi, fold(m));
  for (int q = 0; q <= hi - lo; ++q) folded[q] = 0.0;
  double below = kernel_cumulative(x0 + first * h - x, n);
  for (int m = first; m <= span; ++m) {
    const double above = kernel_cumulative(x0 + (m + 1) * h - x, n);
    folded[fold(m) - lo] += std::max(0.0, above - below);  // round-off at the ends
    below = above;
  }
  int count = 0;
  for (int q = 0; q <= hi - lo; ++q) {
    if (folded[q] == 0.0) continue;
    cell[count] = lo + q;
    weight[count] = folded[q];
    ++count;
  }
  return count;
}

}  // namespace bubbly::filter
