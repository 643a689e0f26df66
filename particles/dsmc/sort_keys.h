// Sorting of the scope keys (id << 32 | index) into id order, free of LAMMPS: a scope is
// rebuilt for every bubble at every reneighbouring, and std::sort of its ~150 keys was a sixth
// of a dense box's DSMC time. An LSD radix sort on the id's three low bytes (one counting pass
// for all three; a byte equal in every key is skipped), std::sort for short lists and for ids
// of 2^24 and beyond; the result is std::sort's, as the ids of a scope are unique.
#pragma once

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace bubbly::dsmc {

inline void sort_by_id(std::vector<uint64_t> &keys, std::vector<uint64_t> &scratch) {
  const std::size_t n = keys.size();
  if (n < 48) {
    std::sort(keys.begin(), keys.end());  // (insertion sort at this size)
    return;
  }
  std::uint32_t count[3][256] = {};
  uint64_t ids = 0;
  for (const uint64_t key : keys) {
    const uint64_t id = key >> 32;
    ++count[0][id & 0xff];
    ++count[1][(id >> 8) & 0xff];
    ++count[2][(id >> 16) & 0xff];
    ids |= id;
  }
  if (ids >> 24) {
    std::sort(keys.begin(), keys.end());
    return;
  }
  scratch.resize(n);
  uint64_t *src = keys.data(), *dst = scratch.data();
  for (int pass = 0; pass < 3; ++pass) {
    const int shift = 32 + 8 * pass;
    std::uint32_t *c = count[pass];
    if (c[(src[0] >> shift) & 0xff] == n) continue;  // this byte is the same in every key
    std::uint32_t sum = 0;
    for (int b = 0; b < 256; ++b) {
      const std::uint32_t here = c[b];
      c[b] = sum;
      sum += here;
    }
    for (std::size_t k = 0; k < n; ++k) dst[c[(src[k] >> shift) & 0xff]++] = src[k];
    std::swap(src, dst);
  }
  if (src != keys.data()) std::copy(src, src + n, keys.data());
}

}  // namespace bubbly::dsmc
