// Pointwise stencils against hand-computed values.
#include <gtest/gtest.h>

#include "grid/stencils.h"

using namespace bubbly::flow::stencil;

TEST(Barton, CentralOnSmoothProfilesUpwindAtExtrema) {
  // linear profile 0, 1, 2, 3: central value 1.5 between the middle cells, either direction
  EXPECT_DOUBLE_EQ(barton(1.0, 0, 1, 2, 3), 1.5);
  EXPECT_DOUBLE_EQ(barton(-1.0, 0, 1, 2, 3), 1.5);
  // a local maximum at the upwind cell: first-order upwind
  EXPECT_DOUBLE_EQ(barton(1.0, 0, 2, 1, 0), 2.0);
  // steep rise behind the upwind cell: limited by 2 phi_C - phi_U = 2 * 1 - 0.5 = 1.5 < central 2.5
  EXPECT_DOUBLE_EQ(barton(1.0, 0.5, 1, 4, 5), 1.5);
}

TEST(Convection, QuickIsExactForQuadraticsCentralForLines) {
  // point values of a parabola at x = -1.5, -0.5, 0.5, 1.5 (unit spacing): QUICK's 3/4 C +
  // 3/8 D - 1/8 U is the parabola through U, C, D at the face x = 0, so exact, from either side
  const auto q = [](double x) { return x * x; };
  const Quick quick;
  EXPECT_NEAR(quick(1.0, q(-1.5), q(-0.5), q(0.5), q(1.5)), 0.0, 1e-15);
  EXPECT_NEAR(quick(-1.0, q(-1.5), q(-0.5), q(0.5), q(1.5)), 0.0, 1e-15);
  // a parabola with a slope, upwind side from the left: q = 2 + 3x - x^2 at x = 0 is 2
  const auto p = [](double x) { return 2 + 3 * x - x * x; };
  EXPECT_NEAR(quick(1.0, p(-1.5), p(-0.5), p(0.5), p(1.5)), 2.0, 1e-14);
  EXPECT_NEAR(quick(-1.0, p(-1.5), p(-0.5), p(0.5), p(1.5)), 2.0, 1e-14);
  // central: exact for lines, the mean of the two cells for anything else
  const Central central;
  EXPECT_DOUBLE_EQ(central(1.0, 0, 1, 2, 3), 1.5);
  EXPECT_DOUBLE_EQ(central(-1.0, 9, 1, 2, -9), 1.5);
  // the functor of the seed's scheme is barton() itself
  EXPECT_DOUBLE_EQ(Barton{}(1.0, 0.5, 1, 4, 5), barton(1.0, 0.5, 1, 4, 5));
}

TEST(Vreman, VanishesForPureShear) {
  const double alpha[3][3] = {{0, 2.0, 0}, {0, 0, 0}, {0, 0, 0}};  // du/dy only
  const double delta[3] = {0.01, 0.01, 0.01};
  EXPECT_EQ(vreman_viscosity(alpha, delta, 1000.0, 0.1), 0.0);
}

TEST(Vreman, MatchesTheHandComputedValueForTwoGradients) {
  // alpha_12 = a, alpha_21 = b: beta_11 = D^2 b^2, beta_22 = D^2 a^2, beta_12 = 0,
  // B = D^4 a^2 b^2, mu_T = rho 2.5 Cs^2 D^2 |a b| / sqrt(a^2 + b^2)
  const double a = 3.0, b = -4.0, D = 0.005, rho = 998.0, cs = 0.1;
  const double alpha[3][3] = {{0, a, 0}, {b, 0, 0}, {0, 0, 0}};
  const double delta[3] = {D, D, D};
  const double expected = rho * 2.5 * cs * cs * D * D * std::fabs(a * b) / std::sqrt(a * a + b * b);
  EXPECT_NEAR(vreman_viscosity(alpha, delta, rho, cs), expected, 1e-15 * expected);
  EXPECT_NEAR(expected, 998.0 * 0.025 * 2.5e-5 * 12.0 / 5.0, 1e-12);
}
