// The sparger's geometry and rates without LAMMPS (particles/sparger/geometry.h): the nozzle
// square, the disc across a nozzle, the uniform draw on it, and the bubbles each nozzle owes.
#include <gtest/gtest.h>

#include <cmath>

#include "sparger/geometry.h"

using namespace bubbly::sparger;

TEST(Sparger, SquareIsCentredAtThePitch) {
  // T1: 7 x 7 at 6.25 mm centred on (0.075, 0.075), 6 mm up
  const auto v = square_nozzles(7, 6.25e-3, 0.075, 0.075, 0.006);
  ASSERT_EQ(v.size(), 49u);
  double sx = 0, sy = 0;
  for (const auto &p : v) sx += p[0], sy += p[1];
  EXPECT_NEAR(sx / 49, 0.075, 1e-15);
  EXPECT_NEAR(sy / 49, 0.075, 1e-15);
  EXPECT_NEAR(v[0][0], 0.075 - 3 * 6.25e-3, 1e-15);
  EXPECT_NEAR(v[1][0] - v[0][0], 6.25e-3, 1e-15);
  EXPECT_NEAR(v[7][1] - v[0][1], 6.25e-3, 1e-15);
  EXPECT_EQ(v[48][2], 0.006);
}

TEST(Sparger, DiscAxesAreOrthonormalAndAcrossTheDirection) {
  const double s = 1 / std::sqrt(3.0);
  for (const std::array<double, 3> &n :
       {std::array<double, 3>{0, 0, 1}, {1, 0, 0}, {0, -1, 0}, {s, s, s}, {0.6, 0, -0.8}}) {
    const auto e = disc_axes(n);
    auto dot = [&](int a, int b, const double *u, const double *v) {
      return u[a] * v[b] + u[a + 1] * v[b + 1] + u[a + 2] * v[b + 2];
    };
    EXPECT_NEAR(dot(0, 0, e.data(), e.data()), 1, 1e-15);
    EXPECT_NEAR(dot(3, 3, e.data(), e.data()), 1, 1e-15);
    EXPECT_NEAR(dot(0, 3, e.data(), e.data()), 0, 1e-15);
    EXPECT_NEAR(dot(0, 0, e.data(), n.data()), 0, 1e-15);
    EXPECT_NEAR(dot(3, 0, e.data(), n.data()), 0, 1e-15);
  }
  const auto up = disc_axes({0, 0, 1});
  EXPECT_EQ(up, (std::array<double, 6>{1, 0, 0, 0, 1, 0}));
}

TEST(Sparger, ReleaseHeightsSpanTheColumnEvenly) {
  EXPECT_EQ(release_height(0, 32, 0.016), 0.0);
  EXPECT_DOUBLE_EQ(release_height(31, 32, 0.016), 0.016);
  EXPECT_DOUBLE_EQ(release_height(1, 32, 0.016), 0.016 / 31);
  EXPECT_EQ(release_height(0, 1, 0.016), 0.0);
}

TEST(Sparger, DiscDrawsAreUniformOnTheDiscAndTheSameForTheSameKey) {
  // uniform on a disc of radius R: |o| <= R, <r^2> = R^2 / 2, <x> = <y> = 0, <x^2> = R^2 / 4
  const double R = 3.125e-3;
  const auto axes = disc_axes({0, 0, 1});
  const int n = 200000;
  double r2 = 0, x = 0, y = 0, x2 = 0, rmax = 0;
  for (int i = 0; i < n; ++i) {
    const auto o = disc_offset(2020, i % 49, double(i / 49), i % 3, R, axes);
    EXPECT_EQ(o[2], 0.0);
    const double q = o[0] * o[0] + o[1] * o[1];
    rmax = std::max(rmax, std::sqrt(q));
    r2 += q, x += o[0], y += o[1], x2 += o[0] * o[0];
  }
  EXPECT_LE(rmax, R);
  // standard errors: r^2 has sd R^2 / sqrt(12), x has sd R / 2 (5 sigma bounds)
  EXPECT_NEAR(r2 / n, R * R / 2, 5 * R * R / std::sqrt(12.0 * n));
  EXPECT_NEAR(x / n, 0, 5 * R / 2 / std::sqrt(double(n)));
  EXPECT_NEAR(y / n, 0, 5 * R / 2 / std::sqrt(double(n)));
  EXPECT_NEAR(x2 / n, R * R / 4, 5 * R * R / 4 / std::sqrt(double(n)) * 1.5);
  // counter-based: the same key, the same point; another candidate, another point
  EXPECT_EQ(disc_offset(7, 3, 1e6, 2, R, axes), disc_offset(7, 3, 1e6, 2, R, axes));
  EXPECT_NE(disc_offset(7, 3, 1e6, 2, R, axes), disc_offset(7, 3, 1e6, 3, R, axes));
}

TEST(Sparger, T1RateIsTheSeedsGasOverItsNozzles) {
  // 0.49 cm/s over 0.15 x 0.15 m through 49 nozzles of 4 mm bubbles: 67.14 bubbles/s each
  const double flow = 0.0049 * 0.15 * 0.15;
  const double rate = bubbles_per_nozzle(flow, 0.004, 49);
  EXPECT_NEAR(rate, flow / (M_PI / 6 * 64e-9) / 49, 1e-12);
  EXPECT_NEAR(rate, 67.14, 0.01);
}
