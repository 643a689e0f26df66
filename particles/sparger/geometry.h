// The sparger's geometry and rates (fix bubble/inject, seed §5.3), free of LAMMPS and MPI, in SI
// units: where the nozzles sit, the disc across each nozzle's direction over which its bubbles
// spread, the heights of the candidate release points, where a counter-based draw puts a bubble
// on that disc, and how many bubbles a nozzle owes per second. Unit-tested (test_sparger.cpp).
#pragma once

#include <Random123/philox.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace bubbly::sparger {

// n x n nozzles at a pitch, centred on (cx, cy), at height z; row by row from the lowest (x
// fastest)
inline std::vector<std::array<double, 3>> square_nozzles(int n, double pitch, double cx, double cy,
                                                         double z) {
  std::vector<std::array<double, 3>> v;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      v.push_back({cx + (i - 0.5 * (n - 1)) * pitch, cy + (j - 0.5 * (n - 1)) * pitch, z});
  return v;
}

// Two unit vectors (e1, e2) spanning the disc across the unit direction n; for n along +z the
// disc is spanned by x and y.
inline std::array<double, 6> disc_axes(const std::array<double, 3> &n) {
  if (n[0] == 0 && n[1] == 0 && n[2] > 0) return {1, 0, 0, 0, 1, 0};
  // e1 = a x n / |a x n| with a the axis least aligned with n, e2 = n x e1
  double a[3] = {0, 0, 0};
  int least = 0;
  for (int d = 1; d < 3; ++d)
    if (std::fabs(n[std::size_t(d)]) < std::fabs(n[std::size_t(least)])) least = d;
  a[least] = 1;
  double e1[3] = {a[1] * n[2] - a[2] * n[1], a[2] * n[0] - a[0] * n[2], a[0] * n[1] - a[1] * n[0]};
  const double len = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
  for (double &c : e1) c /= len;
  return {e1[0],
          e1[1],
          e1[2],
          n[1] * e1[2] - n[2] * e1[1],
          n[2] * e1[0] - n[0] * e1[2],
          n[0] * e1[1] - n[1] * e1[0]};
}

// Height of candidate m of `tries` along the nozzle's direction, evenly over a column of height
// `column` (candidate 0 at the nozzle).
inline double release_height(int m, int tries, double column) {
  return tries > 1 ? column * double(m) / double(tries - 1) : 0.0;
}

// The offset across the nozzle of candidate m of insertion `count` of nozzle k: a point drawn
// uniformly on the disc of radius `jitter` spanned by `axes`, keyed on (seed, k, count, m), so
// that every rank and every layout draws the same point.
inline std::array<double, 3> disc_offset(unsigned seed, int k, double count, int m, double jitter,
                                         const std::array<double, 6> &axes) {
  r123::Philox4x32 rng;
  const auto c = uint64_t(count);
  const uint32_t word = m == 0 ? 1u : 0x100u + uint32_t(m);
  const auto w = rng({{uint32_t(k), uint32_t(c), uint32_t(c >> 32), word}}, {{seed, 0x5a17u}});
  const double rho = jitter * std::sqrt((double(w.v[0]) + 0.5) / 4294967296.0);
  const double phi = 2.0 * M_PI * (double(w.v[1]) + 0.5) / 4294967296.0;
  const double a = rho * std::cos(phi), b = rho * std::sin(phi);
  std::array<double, 3> o;
  for (int d = 0; d < 3; ++d) o[std::size_t(d)] = a * axes[std::size_t(d)] + b * axes[std::size_t(d + 3)];
  return o;
}

// Bubbles each of `nozzles` nozzles owes per second for a gas flow (m^3/s) of bubbles of
// diameter d.
inline double bubbles_per_nozzle(double flow, double d, int nozzles) {
  const double vb = M_PI / 6.0 * d * d * d;
  return flow / (vb * double(nozzles));
}

}  // namespace bubbly::sparger
