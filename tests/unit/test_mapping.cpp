// The bubble <-> cell map of the filter (particles/filter/mapping.h): gather of a constant is
// the constant, scatter conserves its total (also folded at walls and across a periodic end),
// gather and scatter are adjoint, the fixed-point deposit equals the floating one, and the
// self fraction tends to the kernel's analytic (5 / (7 n))^3.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "bubbly/coupler/coupler.h"
#include "filter/mapping.h"

using namespace bubbly;
using filter::Stencil;

namespace {

// a 10 x 8 x 6 grid of 5 mm cells, optionally periodic in x, and a box that holds every cell a
// stencil of half-width n reaches (the images beyond the periodic ends too)
struct Grid {
  coupler::GridSpec grid;
  coupler::IndexBox box;
  double n = 0.0075;
  explicit Grid(bool periodic_x) {
    grid.cells = {10, 8, 6};
    grid.spacing = {0.005, 0.005, 0.005};
    grid.origin = {0.0, -0.02, 0.01};
    grid.periodic = {periodic_x, false, false};
    box.lo = {periodic_x ? -3 : 0, 0, 0};
    box.hi = {periodic_x ? 13 : 10, 8, 6};
  }
  std::array<double, 3> point(double fx, double fy, double fz) const {
    const double f[3] = {fx, fy, fz};
    std::array<double, 3> x{};
    for (int d = 0; d < 3; ++d)
      x[std::size_t(d)] = grid.origin[std::size_t(d)] +
                          f[d] * grid.cells[std::size_t(d)] * grid.spacing[std::size_t(d)];
    return x;
  }
};

// positions across the box: the centre, next to each wall, in a corner, at a periodic end
std::vector<std::array<double, 3>> positions(const Grid &s) {
  return {s.point(0.5, 0.5, 0.5),       s.point(0.01, 0.5, 0.5),   s.point(0.99, 0.02, 0.97),
          s.point(0.003, 0.004, 0.002), s.point(0.37, 0.81, 0.23), s.point(0.999, 0.5, 0.1)};
}

}  // namespace

TEST(Mapping, GatherOfAConstantIsTheConstant) {
  for (bool periodic : {false, true}) {
    const Grid s(periodic);
    const int nc = 2;
    std::vector<double> by_cell(std::size_t(s.box.cells()) * nc);
    for (std::size_t q = 0; q < by_cell.size(); ++q) by_cell[q] = q % 2 == 0 ? 3.25 : -1.5;
    for (const auto &x : positions(s)) {
      Stencil st;
      filter::make_stencil(x.data(), s.grid, s.n, st);
      ASSERT_EQ(filter::stencil_outside(st, s.box), -1);
      double v[nc];
      filter::gather(st, s.box, by_cell.data(), nc, v);
      EXPECT_NEAR(v[0], 3.25, 1e-14);
      EXPECT_NEAR(v[1], -1.5, 1e-14);
    }
  }
}

TEST(Mapping, GatherUnrolledAndGenericGiveTheSameBits) {
  // the compile-time gathers (up to 16 components) add the same terms in the same order as the
  // run-time loop (more components): every component of a 20-component gather equals, bit for
  // bit, the gathers of its first 1, 3, 13 and 16 components
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (bool periodic : {false, true}) {
    const Grid s(periodic);
    const int wide = 20;
    std::vector<double> by_cell(std::size_t(s.box.cells()) * wide);
    for (double &value : by_cell) value = u(rng);
    for (const auto &x : positions(s)) {
      Stencil st;
      filter::make_stencil(x.data(), s.grid, s.n, st);
      double all[wide];
      filter::gather(st, s.box, by_cell.data(), wide, all);
      for (const int nc : {1, 3, 13, 16}) {
        // the same cells with only the first nc components, cell-major
        std::vector<double> narrow(std::size_t(s.box.cells()) * std::size_t(nc));
        for (std::size_t cell = 0; cell < std::size_t(s.box.cells()); ++cell)
          for (int c = 0; c < nc; ++c)
            narrow[cell * std::size_t(nc) + std::size_t(c)] = by_cell[cell * wide + std::size_t(c)];
        double some[16];
        filter::gather(st, s.box, narrow.data(), nc, some);
        for (int c = 0; c < nc; ++c) EXPECT_EQ(some[c], all[c]) << "nc " << nc << " c " << c;
      }
    }
  }
}

TEST(Mapping, ScatterConservesAndIsTheAdjointOfGather) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (bool periodic : {false, true}) {
    const Grid s(periodic);
    // a field g cell-major (for gather) and the same values component-major (for the check)
    coupler::CellArray g;
    g.resize(s.box, 3);
    for (auto &v : g.data) v = u(rng);
    std::vector<double> by_cell(g.data.size());
    coupler::for_each_cell(s.box, [&](int i, int j, int k) {
      for (int c = 0; c < 3; ++c)
        by_cell[std::size_t(s.box.offset(i, j, k)) * 3 + std::size_t(c)] = g.at(c, i, j, k);
    });
    for (const auto &x : positions(s)) {
      Stencil st;
      filter::make_stencil(x.data(), s.grid, s.n, st);
      const double f[3] = {0.3, -1.7, 2.9};
      filter::CellVectors sums;
      sums.resize(s.box);
      filter::scatter3(st, f, sums);
      double total[3] = {0, 0, 0}, dot = 0;
      coupler::for_each_cell(s.box, [&](int i, int j, int k) {
        for (int c = 0; c < 3; ++c) {
          total[c] += sums.at(i, j, k)[c];
          dot += sums.at(i, j, k)[c] * g.at(c, i, j, k);
        }
      });
      double at_x[3];
      filter::gather(st, s.box, by_cell.data(), 3, at_x);
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(total[c], f[c], 1e-14);
      EXPECT_NEAR(dot, f[0] * at_x[0] + f[1] * at_x[1] + f[2] * at_x[2], 1e-14);
    }
  }
}

TEST(Mapping, FixedPointDepositHoldsTheWholeVolume) {
  const Grid s(false);
  coupler::FixedArray dep;
  dep.resize(s.box, 2);
  double total = 0, volume = 0;
  for (const auto &x : positions(s)) {
    const double v = M_PI / 6 * 64e-9;  // a 4 mm bubble
    Stencil st;
    filter::make_stencil(x.data(), s.grid, s.n, st);
    filter::scatter_fixed(st, v, 1, dep, total);
    volume += v;
  }
  coupler::Fixed sum = 0;
  coupler::for_each_cell(s.box, [&](int i, int j, int k) {
    EXPECT_EQ(dep.at(0, i, j, k), 0);  // only the component asked for
    sum += dep.at(1, i, j, k);
  });
  EXPECT_NEAR(total, volume, 1e-15 * volume);
  EXPECT_NEAR(coupler::from_fixed(sum), volume, 1e-12 * volume);
}

TEST(Mapping, SelfFractionTendsToTheKernelsSquareIntegral) {
  // int h(s)^2 ds = (15 / (16 n))^2 n int (1 - t^2)^4 dt = 225 / (256 n) * 256 / 315 = 5 / (7 n)
  // per axis; the cell integrals of h differ from h times the cell width by O(h^2): the error
  // falls fourfold from n / 7 to n / 14 (half-widths up to 15 cells fit the stencil)
  const double n = 0.01, want = std::pow(5.0 / (7.0 * n), 3);
  double error[2] = {0, 0};
  for (int r = 0; r < 2; ++r) {
    const double h = n / (r == 0 ? 7 : 14);
    coupler::GridSpec g;
    g.cells = {int(std::lround(0.1 / h)), int(std::lround(0.1 / h)), int(std::lround(0.1 / h))};
    g.spacing = {h, h, h};
    g.origin = {0.45, 0.45, 0.45};  // the bubble is far from the walls
    const double x[3] = {0.5 + 0.3 * h, 0.5 + 0.1 * h, 0.5};
    Stencil st;
    filter::make_stencil(x, g, n, st);
    error[r] = 1.0 - filter::self_fraction_per_volume(st, g) / want;
  }
  EXPECT_GT(error[1], 0.0);
  EXPECT_LT(error[1], 4e-3);
  const double order = std::log2(error[0] / error[1]);
  EXPECT_NEAR(order, 2.0, 0.1);
}
