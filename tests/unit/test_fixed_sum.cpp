// The particles -> flow sums are exact: any order, any grouping gives the same bits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>

#include "bubbly/coupler/fixed_sum.h"

using namespace bubbly::coupler;

namespace {
// the integer to_fixed must give, by the library's conversions
Fixed to_fixed_reference(double x) {
  if (!(std::fabs(x) < kFixedMaxMagnitude))
    throw std::range_error("deposit out of the fixed-point range (|x| < 2^30, finite)");
  // ldexp is exact (power of two); nearbyint rounds to nearest, so the conversion is exact
  // for the integer it produces and independent of where it runs.
  const double scaled = std::nearbyint(std::ldexp(x, kFixedFractionBits));
  return Fixed(static_cast<SignedFixed>(scaled));
}
// the double from_fixed must give, by the library's conversion
double from_fixed_reference(Fixed f) {
  return std::ldexp(static_cast<double>(static_cast<SignedFixed>(f)), -kFixedFractionBits);
}
}  // namespace

TEST(FixedSum, OrderAndGroupingDoNotChangeTheBits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  std::vector<double> x(10000);
  for (auto &v : x) v = u(rng) * std::pow(10.0, double(int(rng() % 12)) - 8);
  Fixed forward = 0;
  for (double v : x) forward += to_fixed(v);
  std::shuffle(x.begin(), x.end(), rng);
  // grouped as if 3 ranks each summed a share, then the shares were summed
  Fixed parts[3] = {0, 0, 0};
  for (std::size_t n = 0; n < x.size(); ++n) parts[n % 3] += to_fixed(x[n]);
  EXPECT_TRUE(forward == parts[2] + parts[0] + parts[1]);
  // while plain double sums of the same numbers differ in their last bits
  double d1 = 0, d2 = 0;
  for (double v : x) d1 += v;
  std::sort(x.begin(), x.end());
  for (double v : x) d2 += v;
  EXPECT_NE(d1, d2);
}

TEST(FixedSum, RoundTripIsExactForDyadicValuesAndCloseOtherwise) {
  EXPECT_EQ(from_fixed(to_fixed(0.375)), 0.375);
  EXPECT_EQ(from_fixed(to_fixed(-12345.5)), -12345.5);
  const double v = 4.0 / 3.0 * 3.141592653589793 * std::pow(2e-3, 3);  // a 4 mm bubble, m^3
  EXPECT_NEAR(from_fixed(to_fixed(v)), v, 1e-28);
  EXPECT_EQ(from_fixed(to_fixed(v) + to_fixed(-v)), 0.0);
}

TEST(FixedSum, OutOfRangeIsAnError) {
  EXPECT_THROW(to_fixed(2e9), std::range_error);
  EXPECT_THROW(to_fixed(std::nan("")), std::range_error);
}

TEST(FixedSum, BitConversionGivesTheLibrarysInteger) {
  // every binade the range holds, both signs, and the rounding cases: exact halves (ties to
  // even, odd and even neighbours), just above and below them, and values that round to 0
  std::mt19937_64 rng(11);
  std::vector<double> x = {0.0,
                           -0.0,
                           1.0,
                           -1.0,
                           0.5,
                           std::ldexp(1.0, -96),
                           std::ldexp(1.0, -97),
                           std::ldexp(3.0, -97),
                           std::ldexp(5.0, -98),
                           std::ldexp(1.0, -98),
                           std::ldexp(1.0, -150),
                           5e-324,
                           std::nextafter(kFixedMaxMagnitude, 0.0)};
  for (int e = -160; e < 30; ++e)
    for (int n = 0; n < 200; ++n) {
      const double m = 1.0 + double(rng() >> 12) * std::ldexp(1.0, -52);  // [1, 2)
      x.push_back(std::ldexp(m, e));
      // an exact half at 2^-96 resolution and its neighbours
      const double half = std::ldexp(double(2 * (rng() % 1000000) + 1), -97 + int(rng() % 20));
      x.push_back(half);
      x.push_back(std::nextafter(half, 0.0));
      x.push_back(std::nextafter(half, 1.0));
    }
  std::size_t checked = 0;
  for (double v : x)
    for (double s : {v, -v}) {
      if (!(std::fabs(s) < kFixedMaxMagnitude)) continue;
      EXPECT_TRUE(to_fixed(s) == to_fixed_reference(s)) << s;
      ++checked;
    }
  EXPECT_GT(checked, 150000u);
}

TEST(FixedSum, BackConversionGivesTheLibrarysDouble) {
  // every bit length of the magnitude, both signs, and the rounding cases above 2^64: the bits
  // below the 53 kept exactly half (ties to even, odd and even kept parts), just above and
  // below half, and a half with a far sticky bit
  std::mt19937_64 rng(13);
  std::vector<Fixed> f = {0, 1, 2, Fixed(1) << 64, (Fixed(1) << 64) - 1, (Fixed(1) << 126) - 1};
  for (int bits = 1; bits <= 126; ++bits)
    for (int n = 0; n < 400; ++n) {
      Fixed r = (Fixed(rng()) << 64) | Fixed(rng());
      r &= (Fixed(1) << bits) - 1;
      r |= Fixed(1) << (bits - 1);
      f.push_back(r);
      if (bits > 54) {
        const int below = bits - 53;  // bits dropped by the rounding
        const Fixed kept = r >> below << below, half = Fixed(1) << (below - 1);
        f.push_back(kept | half);                          // a tie
        f.push_back((kept | half) + 1);                    // just above
        f.push_back((kept | half) - 1);                    // just below
        f.push_back((kept + (Fixed(1) << below)) | half);  // a tie, the other parity
        if (below > 2) f.push_back(kept | half | 1);       // a tie broken by the lowest bit
      }
    }
  std::size_t checked = 0;
  for (Fixed v : f)
    for (Fixed s : {v, Fixed(0) - v}) {
      const double got = from_fixed(s), want = from_fixed_reference(s);
      EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << want;
      ++checked;
    }
  EXPECT_GT(checked, 200000u);
}
