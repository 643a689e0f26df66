// DSMC closures against hand-computed values and conservation laws.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "dsmc/kinetics.h"
#include "dsmc/sort_keys.h"

using namespace bubbly::dsmc;

TEST(MaAhmadi, HandComputedValues) {
  EXPECT_DOUBLE_EQ(g0_ma_ahmadi(0.0), 1.0);
  // phi = 0.3: (1 + 0.75 + 0.413136 + 0.121916853) / (1 - (0.3/0.6435)^3)^0.67802
  const double num = 1 + 0.75 + 4.5904 * 0.09 + 4.515439 * 0.027;
  const double den = std::pow(1 - std::pow(0.3 / 0.6435, 3), 0.67802);
  EXPECT_NEAR(g0_ma_ahmadi(0.3), num / den, 1e-14);
  EXPECT_NEAR(g0_ma_ahmadi(0.3), 2.4571, 1e-3);
  EXPECT_TRUE(std::isinf(g0_ma_ahmadi(0.65)));
}

TEST(Enskog, FrequencyFormula) {
  // n = 1e6 m^-3, d = 4 mm, g0 = 1, theta = 1e-4: 4 * 1e6 * 1.6e-5 * sqrt(pi * 1e-4)
  EXPECT_NEAR(enskog_frequency(1e6, 4e-3, 1.0, 1e-4), 64.0 * std::sqrt(M_PI * 1e-4), 1e-12);
}

TEST(HardSphere, ConservesMomentumAlwaysAndEnergyWhenElastic) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> N(0, 1);
  for (double e : {1.0, 0.7, 0.0})
    for (int trial = 0; trial < 100; ++trial) {
      double vi[3], vj[3], n[3];
      for (int d = 0; d < 3; ++d) {
        vi[d] = N(rng);
        vj[d] = N(rng);
        n[d] = N(rng);
      }
      const double nn = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (double &c : n) c /= nn;
      const double mi = 1.0 + trial % 3, mj = 2.5;
      double p0[3], E0 = 0, gn0 = 0;
      for (int d = 0; d < 3; ++d) {
        p0[d] = mi * vi[d] + mj * vj[d];
        E0 += 0.5 * (mi * vi[d] * vi[d] + mj * vj[d] * vj[d]);
        gn0 += (vi[d] - vj[d]) * n[d];
      }
      hard_sphere_collision(mi, mj, e, n, vi, vj);
      double E1 = 0, gn1 = 0;
      for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(mi * vi[d] + mj * vj[d], p0[d], 1e-14 * (std::fabs(p0[d]) + 10));
        E1 += 0.5 * (mi * vi[d] * vi[d] + mj * vj[d] * vj[d]);
        gn1 += (vi[d] - vj[d]) * n[d];
      }
      EXPECT_NEAR(gn1, -e * gn0, 1e-13);  // normal relative velocity reversed and scaled by e
      if (e == 1.0) {
        EXPECT_NEAR(E1, E0, 1e-13 * E0);
      }
      // energy lost: (1 - e^2) mu_red gn^2 / 2
      EXPECT_NEAR(E0 - E1, 0.5 * (1 - e * e) * mi * mj / (mi + mj) * gn0 * gn0, 1e-12 * E0);
    }
}

TEST(CollisionProbability, GivesTheEnskogRatePerParticle) {
  // expected P over the scope (N_s partners, each drawn with 1/N_s), times two ends per pair,
  // divided by dt, is n pi d^2 g g0: the Enskog rate for relative speed g
  const double n_scope = 50, v_scope = 1e-5, d = 4e-3, g = 0.02, g0 = 1.7, dt = 1e-3;
  const double rate = 2.0 * collision_probability(int(n_scope), v_scope, d, g, g0, dt) / dt;
  EXPECT_NEAR(rate, n_scope / v_scope * M_PI * d * d * g * g0, 1e-9 * rate);
}

TEST(Santos, ReducesToTheMonodisperseValueAndScalesWithSize) {
  const double phi = 0.2, g = g0_ma_ahmadi(phi);
  EXPECT_NEAR(g0_santos(g, phi, 4e-3, 4e-3, 4e-3), g, 1e-14);
  // d_i = 2 mm, d_j = 6 mm, Sauter mean 5 mm: factor 12 / (5 * 4) = 0.6
  const double base = 1 / 0.8;
  EXPECT_NEAR(g0_santos(g, phi, 2e-3, 6e-3, 5e-3), base + (g - base) * 0.6, 1e-14);
}

TEST(ScopeKeys, SortIsStdSort) {
  // unique ids in the high word (dense, sparse, beyond 2^24, and bunched: most in a narrow
  // range with a few far off, which crowds the buckets), any low word
  std::mt19937_64 rng(11);
  std::vector<uint64_t> scratch;
  for (const uint64_t id_range : {uint64_t(200), uint64_t(100000), uint64_t(1) << 31, uint64_t(0)})
    for (const std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(16), std::size_t(17),
                                std::size_t(47), std::size_t(48),
                                std::size_t(153), std::size_t(1000)}) {
      std::vector<uint64_t> ids;
      const std::size_t want = id_range ? std::min<std::size_t>(n, id_range) : n;
      while (ids.size() < want) {
        // bunched: 9 in 10 among 2000 consecutive ids, the rest anywhere below 10^6
        const uint64_t id = id_range ? rng() % id_range
                                     : (rng() % 10 ? 500000 + rng() % 2000 : rng() % 1000000);
        if (std::find(ids.begin(), ids.end(), id) == ids.end()) ids.push_back(id);
      }
      std::vector<uint64_t> keys;
      for (const uint64_t id : ids) keys.push_back(id << 32 | (rng() & 0xffffffffu));
      std::vector<uint64_t> expect = keys;
      std::sort(expect.begin(), expect.end());
      std::vector<uint64_t> hinted = keys;
      sort_by_id(keys, scratch);
      EXPECT_EQ(keys, expect) << "n " << n << " ids below " << id_range << " (0: bunched)";
      // with the hint, whichever sort it picks: after bunched ids (on), and after spread ones
      for (unsigned hint : {0u, 1u, 15u})
        for (int again = 0; again < 2; ++again) {
          std::vector<uint64_t> k = hinted;
          sort_by_id(k, scratch, &hint);
          EXPECT_EQ(k, expect) << "n " << n << " ids below " << id_range << " hint " << hint;
        }
    }
}
