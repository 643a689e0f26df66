// Interphase force closures (seed Table 2) against hand-computed values, limits, continuity and
// sign conventions. Properties: seed Tables 5-6 (air bubble, d = 4 mm, in water).
#include <gtest/gtest.h>

#include <cstdio>

#include "closures/closures.h"

using namespace bubbly::closures;

namespace {
constexpr double rho_l = 1000, rho_g = 1, mu_l = 1.002e-3, sigma = 72.86e-3, d = 4e-3, g = 9.81;
// V = pi/6 (4e-3)^3 = 3.3510322e-8 m^3
const double V = sphere_volume(d);
}  // namespace

TEST(ClosureGroups, HandComputedValues) {
  EXPECT_NEAR(V, 3.3510322e-8, 1e-15);
  // Re = 1000 * 0.2 * 4e-3 / 1.002e-3 = 0.8 / 1.002e-3 = 798.4032
  EXPECT_NEAR(reynolds(rho_l, mu_l, 0.2, d), 798.4032, 1e-4);
  // Eo = 9.81 * 999 * 1.6e-5 / 0.07286 = 0.15680304 / 0.07286 = 2.1521142
  const double Eo = eotvos(rho_l, rho_g, g, d, sigma);
  EXPECT_NEAR(Eo, 2.1521142, 1e-7);
  // Eo^0.757 = exp(0.757 ln 2.1521142) = 1.786340; E = 1 / (1 + 0.163 * 1.786340) = 0.774483
  EXPECT_NEAR(aspect_ratio_wellek(Eo), 0.774483, 1e-6);
  // Eo_d = Eo (1 + 0.163 Eo^0.757)^(2/3) = 2.1521142 * 1.291173^(2/3) = 2.1521142 * 1.185737
  //      = 2.551863 (the seed's printed Eo / E with 0.136 would give 2.674972)
  EXPECT_NEAR(eotvos_horizontal(Eo), 2.551863, 1e-6);
  EXPECT_DOUBLE_EQ(aspect_ratio_wellek(0), 1.0);  // a sphere
}

TEST(ClosureGravityPressure, HydrostaticPressureGivesArchimedesBuoyancy) {
  const double gv[3] = {0, 0, -g};
  double FG[3], FP[3];
  gravity_force(rho_g, V, gv, FG);
  // F_G,z = -1 * 3.3510322e-8 * 9.81 = -3.2873626e-7 N
  EXPECT_NEAR(FG[2], -3.2873626e-7, 1e-14);
  EXPECT_EQ(FG[0], 0.0);
  // hydrostatic liquid: grad p = rho_l g = (0, 0, -9810) Pa/m -> F_P = -V grad p, upwards
  const double grad_p[3] = {rho_l * gv[0], rho_l * gv[1], rho_l * gv[2]};
  pressure_gradient_force(V, grad_p, FP);
  EXPECT_NEAR(FP[2], 3.2873626e-4, 1e-11);  // 3.3510322e-8 * 9810 N
  // net: (rho_l - rho_g) V g = 999 * 3.2873626e-7 = 3.2840752e-4 N upwards
  EXPECT_NEAR(FG[2] + FP[2], 3.2840752e-4, 1e-11);
}

TEST(ClosureDrag, TomiyamaHandComputedValues) {
  // Re = 1, small Eo: 16 * (1 + 0.15) = 18.4 < 48 -> 18.4; 24 * 1.15 = 27.6 < 72 -> 27.6
  EXPECT_NEAR(drag_coefficient_tomiyama(1, 0.01, DragVariant::pure), 18.4, 1e-12);
  EXPECT_NEAR(drag_coefficient_tomiyama(1, 0.01, DragVariant::slightly_contaminated), 27.6, 1e-12);
  EXPECT_NEAR(drag_coefficient_tomiyama(1, 0.01, DragVariant::contaminated), 27.6, 1e-12);
  // Re = 100, Eo = 0.1: 100^0.687 = 23.65919, 1 + 0.15 * 23.65919 = 4.548879;
  //   pure: min(0.16 * 4.548879 = 0.727821, 0.48) = 0.48 (shape term 8/3 * 0.1/4.1 = 0.065041)
  //   slightly: min(0.24 * 4.548879 = 1.091731, 0.72) = 0.72;  contaminated: 1.091731
  EXPECT_NEAR(drag_coefficient_tomiyama(100, 0.1, DragVariant::pure), 0.48, 1e-12);
  EXPECT_NEAR(drag_coefficient_tomiyama(100, 0.1, DragVariant::slightly_contaminated), 0.72, 1e-12);
  EXPECT_NEAR(drag_coefficient_tomiyama(100, 0.1, DragVariant::contaminated), 1.091731, 1e-6);
  // Re = 1000, Eo = 2.1521142: shape term 8/3 * 2.1521142 / 6.1521142 = 0.932845 wins for all
  for (auto var :
       {DragVariant::pure, DragVariant::slightly_contaminated, DragVariant::contaminated})
    EXPECT_NEAR(drag_coefficient_tomiyama(1000, 2.1521142, var), 0.932845, 1e-6);
  EXPECT_TRUE(std::isinf(drag_coefficient_tomiyama(0, 1)));
}

TEST(ClosureDrag, CreepingFlowLimits) {
  // Re -> 0: C_D Re -> 16 for a clean bubble (Hadamard-Rybczynski), 24 when contaminated (Stokes)
  const double Re = 1e-8;
  EXPECT_NEAR(drag_coefficient_tomiyama(Re, 1, DragVariant::pure) * Re, 16.0, 1e-4);
  EXPECT_NEAR(drag_coefficient_tomiyama(Re, 1, DragVariant::slightly_contaminated) * Re, 24.0,
              1e-4);
  EXPECT_NEAR(drag_coefficient_tomiyama(Re, 1, DragVariant::contaminated) * Re, 24.0, 1e-4);
  // large Eo and Re: the shape term tends to its cap 8/3; Eo = 1e6: 8/3 * 1e6 / (1e6 + 4)
  // = 2.6666560
  EXPECT_NEAR(drag_coefficient_tomiyama(1e5, 1e6), 2.6666560, 1e-7);
  EXPECT_LT(drag_coefficient_tomiyama(1e5, 1e6), 8.0 / 3.0);
}

TEST(ClosureDrag, SwarmCorrectionOfTable2) {
  EXPECT_DOUBLE_EQ(swarm_drag_factor(1.0, 2.0), 1.0);  // a single bubble
  // eps_l = 0.8, Eo = 2: eps_b = 0.2, (1 - 0.2)(1 + 18 * 0.2 / 2) = 0.8 * 2.8 = 2.24
  EXPECT_NEAR(swarm_drag_factor(0.8, 2.0), 2.24, 1e-14);
  // eps_l = 0.9, Eo = 4: 0.9 * (1 + 18 * 0.1 / 4) = 0.9 * 1.45 = 1.305
  EXPECT_NEAR(swarm_drag_factor(0.9, 4.0), 1.305, 1e-14);
}

TEST(ClosureDrag, ForceHandComputedAndOpposesSlip) {
  // C_D = 1, d = 4 mm, v = (0, 0, 0.2), u = (0.1, 0, 0): w = (-0.1, 0, 0.2), |w| = sqrt(0.05)
  // = 0.2236068; prefactor 0.5 * 1000 * pi * (2e-3)^2 * 0.2236068 = 1.4049629e-3 kg/s
  const double v[3] = {0, 0, 0.2}, u[3] = {0.1, 0, 0};
  double F[3], R[3];
  drag_force(1.0, rho_l, d, v, u, F);
  EXPECT_NEAR(F[0], 1.4049629e-4, 1e-11);
  EXPECT_NEAR(F[1], 0.0, 1e-20);
  EXPECT_NEAR(F[2], -2.8099259e-4, 1e-11);
  // Newton's third law: swapping the roles of bubble and liquid reverses the force exactly
  drag_force(1.0, rho_l, d, u, v, R);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(R[k], -F[k]);
  // zero slip: zero force, no NaN from |w| = 0 (or from C_D = inf at Re = 0 if guarded upstream)
  drag_force(1.0, rho_l, d, v, v, F);
  for (double f : F) EXPECT_EQ(f, 0.0);
}

TEST(ClosureDrag, TerminalVelocityOfA4mmAirBubbleInWater) {
  // Eo = 2.1521142 -> C_D = 0.932845 (shape branch; at Re ~ 945, 48/Re = 0.0508 is far below)
  // U = sqrt(4 g d (rho_l - rho_g) / (3 C_D rho_l)) = sqrt(0.15680304 / 2.798536) = 0.236707 m/s
  const TerminalRise t = terminal_velocity(d, rho_l, rho_g, mu_l, sigma, g, DragVariant::pure);
  std::printf(
      "terminal rise velocity of a 4 mm air bubble in water (Tomiyama pure): %.6f m/s "
      "(Re = %.2f, Eo = %.4f, C_D = %.6f)\n",
      t.velocity, t.reynolds, t.eotvos, t.drag_coefficient);
  EXPECT_NEAR(t.velocity, 0.237, 0.01 * 0.237);  // the number, within 1 %
  EXPECT_NEAR(t.velocity, 0.236707, 1e-6);       // the closed form above
  EXPECT_NEAR(t.reynolds, 944.94, 0.01);
  EXPECT_NEAR(t.drag_coefficient, 0.932845, 1e-6);
  // the balance it solves: F_G + F_P + F_D = 0 with the closures above
  const double gv[3] = {0, 0, -g}, grad_p[3] = {0, 0, -rho_l * g}, u[3] = {0, 0, 0};
  const double v[3] = {0, 0, t.velocity};
  double FG[3], FP[3], FD[3];
  gravity_force(rho_g, V, gv, FG);
  pressure_gradient_force(V, grad_p, FP);
  drag_force(t.drag_coefficient, rho_l, d, v, u, FD);
  EXPECT_NEAR(FG[2] + FP[2] + FD[2], 0.0, 1e-12 * FP[2]);
  // Stokes regime check of the solver on another branch: a 0.1 mm bubble, contaminated water
  // (C_D = 24/Re (1 + 0.15 Re^0.687) at Re ~ 0.5): U is near Stokes' (rho_l - rho_g) g d^2 / (18
  // mu)
  const TerminalRise s =
      terminal_velocity(1e-4, rho_l, rho_g, mu_l, sigma, g, DragVariant::contaminated);
  const double stokes = (rho_l - rho_g) * g * 1e-8 / (18 * mu_l);  // 5.4334e-3 m/s
  EXPECT_LT(s.velocity, stokes);
  EXPECT_GT(s.velocity, 0.9 * stokes);
  const double Cd = 24 / s.reynolds * (1 + 0.15 * std::pow(s.reynolds, 0.687));
  EXPECT_NEAR(s.drag_coefficient, Cd, 1e-12 * Cd);
}

TEST(ClosureStokes, BubbleStokesNumberOfA4mmAirBubbleInWater) {
  // St = 4 (rho_g / rho_l + Cvm) / (3 C_D) with C_D = 0.932845 at terminal rise (test above):
  // 4 (0.001 + 0.5) / 2.798535 = 0.716089; and the same from its definition through U_T
  const double st = bubble_stokes_number(d, rho_l, rho_g, mu_l, sigma, g, DragVariant::pure);
  EXPECT_NEAR(st, 4.0 * (rho_g / rho_l + 0.5) / (3.0 * 0.932845), 1e-6);
  EXPECT_NEAR(st, 0.716089, 2e-6);
  const double U = terminal_velocity(d, rho_l, rho_g, mu_l, sigma, g).velocity;
  EXPECT_NEAR(st, (rho_g + 0.5 * rho_l) * U * U / ((rho_l - rho_g) * g * d), 1e-12);
  // a 1 mm bubble is nearly spherical and inertial on its own scale: C_D on the viscous branch
  // 48/Re is small, U_T large for its size, St > 1 (no nearest-neighbour collisions)
  EXPECT_GT(bubble_stokes_number(1e-3, rho_l, rho_g, mu_l, sigma, g), 1.0);
  // without virtual mass the gas alone has almost no inertia
  EXPECT_LT(bubble_stokes_number(d, rho_l, rho_g, mu_l, sigma, g, DragVariant::pure, 0.0), 0.01);
}

TEST(ClosureLift, TomiyamaHandComputedValues) {
  // Eo_d < 4: Re = 1: 0.288 tanh(0.121) = 0.288 * 0.1204136 = 0.0346789 < f(2) = 0.378
  //   f(2) = 0.00105*8 - 0.0159*4 - 0.0204*2 + 0.474 = 0.0084 - 0.0636 - 0.0408 + 0.474 = 0.378
  EXPECT_NEAR(lift_coefficient_tomiyama(1, 2), 0.0346789, 1e-7);
  EXPECT_NEAR(lift_coefficient_tomiyama(1000, 2), 0.288, 1e-12);
  // f(3.5) = 0.04501875 - 0.194775 - 0.0714 + 0.474 = 0.25284375 < 0.288
  EXPECT_NEAR(lift_coefficient_tomiyama(1000, 3.5), 0.25284375, 1e-12);
  // 4 <= Eo_d <= 10.7: f alone, whatever Re; f(6) = 0.2268 - 0.5724 - 0.1224 + 0.474 = 0.006
  EXPECT_NEAR(lift_coefficient_tomiyama(1, 6), 0.006, 1e-12);
  EXPECT_NEAR(lift_coefficient_tomiyama(1000, 6), 0.006, 1e-12);
  // f(10) = 1.05 - 1.59 - 0.204 + 0.474 = -0.27
  EXPECT_NEAR(lift_coefficient_tomiyama(1000, 10), -0.27, 1e-12);
  EXPECT_DOUBLE_EQ(lift_coefficient_tomiyama(1000, 12), -0.27);
  // the seed's bubble: Eo_d = 2.551863, Re ~ 945 -> 0.288 (f = 0.33585 is larger)
  EXPECT_NEAR(lift_coefficient_tomiyama(944.94, 2.551863), 0.288, 1e-12);
}

TEST(ClosureLift, ContinuityAtTheBranchBounds) {
  const double h = 1e-9;
  // Eo_d = 4, Re >= 7.37: continuous, f(4) = 0.0672 - 0.2544 - 0.0816 + 0.474 = 0.2052
  EXPECT_NEAR(lift_coefficient_tomiyama(100, 4 - h), 0.2052, 1e-8);
  EXPECT_NEAR(lift_coefficient_tomiyama(100, 4), 0.2052, 1e-12);
  // Eo_d = 4, Re = 1: DIScontinuous, 0.0346789 just below, 0.2052 at and above
  EXPECT_NEAR(lift_coefficient_tomiyama(1, 4 - h), 0.0346789, 1e-7);
  EXPECT_NEAR(lift_coefficient_tomiyama(1, 4), 0.2052, 1e-12);
  // Eo_d = 10.7: DIScontinuous, f(10.7) = 1.28629515 - 1.820391 - 0.21828 + 0.474 = -0.27837585
  EXPECT_NEAR(lift_coefficient_tomiyama(100, 10.7), -0.27837585, 1e-10);
  EXPECT_DOUBLE_EQ(lift_coefficient_tomiyama(100, 10.7 + h), -0.27);
}

TEST(ClosureLift, ForceHandComputedAndSign) {
  // vertical liquid velocity growing with x: u = (0, 0, gamma x), curl u = (0, -gamma, 0);
  // bubble rising faster than the liquid: w = (0, 0, 0.2), gamma = 2 1/s
  // w x curl u = (0*0 - 0.2*(-2), 0.2*0 - 0*0, 0) = (0.4, 0, 0)
  // F_L = -0.288 * 1000 * 3.3510322e-8 * (0.4, 0, 0) = (-3.8603891e-6, 0, 0) N:
  // towards the slower liquid (the wall of an upflow pipe), as Tomiyama's positive C_L does
  const double v[3] = {0, 0, 0.2}, u[3] = {0, 0, 0}, curl[3] = {0, -2, 0};
  double F[3], R[3];
  lift_force(0.288, rho_l, V, v, u, curl, F);
  EXPECT_NEAR(F[0], -3.8603891e-6, 1e-13);
  EXPECT_EQ(F[1], 0.0);
  EXPECT_EQ(F[2], 0.0);
  // large bubbles (C_L < 0) go the other way; the force reverses with the slip and does no work on
  // it
  lift_force(-0.27, rho_l, V, v, u, curl, R);
  EXPECT_GT(R[0], 0.0);
  const double w2[3] = {0.05, -0.1, 0.2}, c2[3] = {1.5, -2, 0.7};
  lift_force(0.288, rho_l, V, w2, u, c2, F);
  lift_force(0.288, rho_l, V, u, w2, c2, R);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(R[k], -F[k]);
  EXPECT_NEAR(F[0] * w2[0] + F[1] * w2[1] + F[2] * w2[2], 0.0, 1e-20);
}

TEST(ClosureVirtualMass, ForceAndImplicitAcceleration) {
  // bubble accelerating at 1 m/s^2 up in liquid at rest:
  // F_VM = -0.5 * 1000 * 3.3510322e-8 * 1 = -1.6755161e-5 N
  const double a_b[3] = {0, 0, 1}, a_l[3] = {0, 0, 0};
  double F[3];
  virtual_mass_force(rho_l, V, a_b, a_l, F);
  EXPECT_NEAR(F[2], -1.6755161e-5, 1e-12);
  // moving with the liquid's acceleration: no added-mass force
  virtual_mass_force(rho_l, V, a_b, a_b, F);
  EXPECT_EQ(F[2], 0.0);

  // effective mass: m_b + C_VM rho_l V = 3.3510322e-8 + 1.6755161e-5 = 1.6788671e-5 kg
  const double m_b = rho_g * V;
  EXPECT_NEAR(virtual_mass_effective_mass(m_b, rho_l, V), 1.6788671e-5, 1e-12);
  // a bubble released at rest in liquid at rest, net buoyancy only (F_other = 3.2840752e-4 N):
  // a = 3.2840752e-4 / 1.6788671e-5 = 19.561 m/s^2, about 2 g (the classic limit for rho_g -> 0)
  const double F_other[3] = {0, 0, 3.2840752e-4};
  double a[3];
  virtual_mass_acceleration(m_b, rho_l, V, F_other, a_l, a);
  EXPECT_NEAR(a[2], 19.561, 1e-3);
  // the acceleration satisfies the explicit balance m_b a = F_other + F_VM(a), also with Du/Dt != 0
  const double DuDt[3] = {0.3, -0.2, 1.1}, Fo[3] = {1e-5, 2e-6, 3.2840752e-4};
  virtual_mass_acceleration(m_b, rho_l, V, Fo, DuDt, a);
  virtual_mass_force(rho_l, V, a, DuDt, F);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(m_b * a[k], Fo[k] + F[k], 1e-18);
}

TEST(ClosureWall, CoefficientHandComputedValues) {
  // 1 <= Eo <= 5: exp(-0.933 Eo + 0.179); Eo = 1: exp(-0.754) = 0.4704809, Eo = 3: exp(-2.62)
  // = 0.0728029, the seed's bubble Eo = 2.1521142: exp(-1.8289225) = 0.1605865
  for (auto form : {WallCoefficient::tomiyama1998, WallCoefficient::frank2008}) {
    EXPECT_NEAR(wall_coefficient_tomiyama(1, form), 0.4704809, 1e-7);
    EXPECT_NEAR(wall_coefficient_tomiyama(3, form), 0.0728029, 1e-7);
    EXPECT_NEAR(wall_coefficient_tomiyama(2.1521142, form), 0.1605865, 1e-7);
  }
  // 5 < Eo <= 33, Eo = 10: Tomiyama 0.07 + 0.04 = 0.11; Frank 0.0599 - 0.0187 = 0.0412
  EXPECT_NEAR(wall_coefficient_tomiyama(10), 0.11, 1e-14);
  EXPECT_NEAR(wall_coefficient_tomiyama(10, WallCoefficient::frank2008), 0.0412, 1e-14);
  // Eo = 5: Tomiyama's form jumps, exp(-4.486) = 0.0112656 -> 0.007 * 5 + 0.04 = 0.075;
  // Frank's is continuous: 0.00599 * 5 - 0.0187 = 0.01125
  EXPECT_NEAR(wall_coefficient_tomiyama(5), 0.0112656, 1e-7);
  EXPECT_NEAR(wall_coefficient_tomiyama(5 + 1e-9), 0.075, 1e-9);
  EXPECT_NEAR(wall_coefficient_tomiyama(5 + 1e-9, WallCoefficient::frank2008), 0.01125, 1e-7);
  // outside [1, 33]: Tomiyama held at the ends (0.4704809, 0.007 * 33 + 0.04 = 0.271); Frank 0.47
  // and 0.179 (= 0.00599 * 33 - 0.0187 = 0.17897, continuous)
  EXPECT_NEAR(wall_coefficient_tomiyama(0.5), 0.4704809, 1e-7);
  EXPECT_NEAR(wall_coefficient_tomiyama(40), 0.271, 1e-14);
  EXPECT_DOUBLE_EQ(wall_coefficient_tomiyama(0.5, WallCoefficient::frank2008), 0.47);
  EXPECT_DOUBLE_EQ(wall_coefficient_tomiyama(40, WallCoefficient::frank2008), 0.179);
  EXPECT_NEAR(wall_coefficient_tomiyama(33, WallCoefficient::frank2008), 0.17897, 1e-12);
}

TEST(ClosureWall, ForceHandComputedAndAntisymmetric) {
  // C_W = 0.1, d = 4 mm, y = 10 mm, D = 40 mm, |v - u| = 0.2 m/s:
  // 1/y^2 - 1/(D-y)^2 = 1e4 - 1111.111 = 8888.889 1/m^2; * d/2 = 17.777778 1/m; * rho_l = 17777.78;
  // * |w|^2 = 0.04 -> 711.1111; * C_W -> 71.11111 N/m^3; * V -> 2.3829562e-6 N, along n_in
  const double v[3] = {0, 0, 0.2}, u[3] = {0, 0, 0}, n_in[3] = {1, 0, 0};
  double F[3], G[3];
  wall_lubrication_force(0.1, d, 0.01, 0.04, rho_l, V, v, u, n_in, F);
  EXPECT_NEAR(F[0], 2.3829562e-6, 1e-13);
  EXPECT_EQ(F[1], 0.0);
  EXPECT_EQ(F[2], 0.0);
  // mirror position y -> D - y: equal and opposite (pushed away from the other wall)
  wall_lubrication_force(0.1, d, 0.03, 0.04, rho_l, V, v, u, n_in, G);
  EXPECT_NEAR(G[0], -F[0], 1e-18);
  // the centre line: none
  wall_lubrication_force(0.1, d, 0.02, 0.04, rho_l, V, v, u, n_in, G);
  EXPECT_EQ(G[0], 0.0);
  // quadratic in the slip: independent of its sign, 4x for 2x
  const double v2[3] = {0, 0, -0.4};
  wall_lubrication_force(0.1, d, 0.01, 0.04, rho_l, V, v2, u, n_in, G);
  EXPECT_NEAR(G[0], 4 * F[0], 1e-18);
}
