// Exact, order-independent accumulation of per-cell contributions (particles -> flow).
// A contribution x is stored as round(x * 2^96) in a 128-bit integer. Integer addition is
// associative, so the per-cell sum is bitwise the same whichever ranks deposited in whichever
// order -- the DESIGN.md requirement that particles -> flow sums not depend on the A:B layout.
// Range: |sum| < 2^31 in the field's units per cell; resolution 2^-96 (1.3e-29).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace bubbly::coupler {

__extension__ using Fixed =
    unsigned __int128;  // two's complement; unsigned so that overflow wraps defined
__extension__ using SignedFixed = __int128;

constexpr int kFixedFractionBits = 96;
constexpr double kFixedMaxMagnitude = 1073741824.0;  // 2^30 per contribution

// round(x * 2^96) to nearest, ties to even, as a two's-complement Fixed: the integer that
// nearbyint(ldexp(x, 96)) gives, taken from x's bits (x = m 2^(e - 1075) with a 53-bit m)
// rather than through the library's double -> 128-bit conversion, which cost a few per cent of
// a column's run (a bubble's volume deposit makes one conversion per stencil cell)
inline Fixed to_fixed(double x) {
  if (!(std::fabs(x) < kFixedMaxMagnitude))
    throw std::range_error("deposit out of the fixed-point range (|x| < 2^30, finite)");
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const int e = int((bits >> 52) & 0x7ff);
  if (e == 0) return 0;  // zero or subnormal: |x| 2^96 < 2^-926 rounds to 0
  const std::uint64_t m = (bits & ((std::uint64_t(1) << 52) - 1)) | (std::uint64_t(1) << 52);
  const int shift = e - 1075 + kFixedFractionBits;  // x 2^96 = m 2^shift, shift < 74 here
  Fixed magnitude = 0;
  if (shift >= 0) {
    magnitude = Fixed(m) << shift;
  } else if (shift > -64) {
    const int r = -shift;
    std::uint64_t q = m >> r;
    const std::uint64_t rest = m & ((std::uint64_t(1) << r) - 1), half = std::uint64_t(1)
                                                                         << (r - 1);
    if (rest > half || (rest == half && (q & 1))) ++q;
    magnitude = q;
  }  // else m 2^shift < 2^-11: 0
  return (bits >> 63) ? Fixed(0) - magnitude : magnitude;
}

// f 2^-96 rounded to nearest, ties to even: the double that
// ldexp(double(SignedFixed(f)), -96) gives, by the hardware's 64-bit conversion instead of the
// library's 128-bit one (four per cell and flow step on the flow side). A magnitude above 2^64
// keeps its top 64 bits with the rest folded into the lowest as a sticky bit, which rounds as
// the whole would (53 < 63); scaling by a power of two is exact in the range.
inline double from_fixed(Fixed f) {
  // 2^p as a double from its exponent field (p > -1023 here): multiplying by it is exact, and
  // inline where ldexp is a library call
  auto power_of_two = [](int p) {
    const std::uint64_t bits = std::uint64_t(1023 + p) << 52;
    double d;
    std::memcpy(&d, &bits, sizeof d);
    return d;
  };
  const bool negative = static_cast<SignedFixed>(f) < 0;
  const Fixed magnitude = negative ? Fixed(0) - f : f;
  const std::uint64_t hi = std::uint64_t(magnitude >> 64);
  double v;
  if (hi == 0) {
    v = double(std::uint64_t(magnitude)) * power_of_two(-kFixedFractionBits);
  } else {
    const int shift = 64 - __builtin_clzll(hi);  // magnitude >> shift has 64 bits
    std::uint64_t top = std::uint64_t(magnitude >> shift);
    if (magnitude & ((Fixed(1) << shift) - 1)) top |= 1;
    v = double(top) * power_of_two(shift - kFixedFractionBits);
  }
  return negative ? -v : v;
}

}  // namespace bubbly::coupler
