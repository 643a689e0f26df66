// Cost of the flow side's fixed-point -> double conversion of the deposits (coupler/include/
// bubbly/coupler/fixed_sum.h, from_fixed), against the library's 128-bit conversion it
// replaced, on 1.6 x 10^5 values of a bubble column's scale (gas volumes ~1e-8 m^3: magnitudes
// above 2^64, the sticky-bit path). Prints ns per conversion, three times, and checks the sums
// agree. Build and run:
//   g++ -O2 -std=c++17 -Icoupler/include bench/fixed_conversion.cpp -o /tmp/fixed_conversion
//   /tmp/fixed_conversion
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "bubbly/coupler/fixed_sum.h"

using namespace bubbly::coupler;

namespace {
double library(Fixed f) {
  return std::ldexp(static_cast<double>(static_cast<SignedFixed>(f)), -kFixedFractionBits);
}
}  // namespace

int main() {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Fixed> values(160000);  // four per cell of a 40 000-cell rank
  for (auto &f : values) f = to_fixed(u(rng) * 1e-8);
  const int repeat = 100;
  const double n = double(values.size()) * repeat;
  for (int round = 0; round < 3; ++round) {
    double a = 0, b = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
      for (Fixed f : values) a += library(f);
    const auto t1 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
      for (Fixed f : values) b += from_fixed(f);
    const auto t2 = std::chrono::steady_clock::now();
    std::printf("library %.2f ns, from_fixed %.2f ns per conversion%s\n",
                1e9 * std::chrono::duration<double>(t1 - t0).count() / n,
                1e9 * std::chrono::duration<double>(t2 - t1).count() / n,
                a == b ? "" : " (SUMS DIFFER)");
  }
  return 0;
}
