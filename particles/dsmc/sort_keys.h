// Sorting of the scope keys (id << 32 | index) into id order, free of LAMMPS: a scope is
// rebuilt for every bubble at every reneighbouring, and sorting its ~150 keys is a third of the
// rebuild. A bucket sort on the ids' range (about two buckets per key, one counting pass) and an
// insertion sort of what the buckets leave out of order; when the ids crowd into a few buckets
// (a column's bubbles rise in the batches they were released in, with consecutive ids), an LSD
// radix sort on the id's three low bytes, whose cost does not depend on how the ids spread;
// std::sort for lists of 16 keys or fewer and ids of 2^24 and beyond. The result is
// std::sort's, as the ids of a scope are unique.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace bubbly::dsmc {

namespace detail {
// one counting pass for the three bytes, then a scatter pass per byte (a byte equal in every
// key is skipped)
inline void radix_sort_by_id(std::vector<uint64_t> &keys, std::vector<uint64_t> &scratch) {
  const std::size_t n = keys.size();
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
    if (c[(src[0] >> shift) & 0xff] == n) continue;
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
}  // namespace detail

// `bunched`, if given, carries from one call to the next whether the ids crowded the buckets:
// the scopes that follow (the neighbours, whose ids spread alike) then go to the radix sort at
// once, every 16th trying the buckets again
inline void sort_by_id(std::vector<uint64_t> &keys, std::vector<uint64_t> &scratch,
                       unsigned *bunched = nullptr) {
  const std::size_t n = keys.size();
  // std::sort from 17 keys on partitions, and on random ids mispredicts most of its branches:
  // 0.5-1.4 us for 24-47 keys against 0.16-0.3 us for the buckets (a dilute scope's size)
  if (n <= 16) {
    std::sort(keys.begin(), keys.end());  // (insertion sort at this size)
    return;
  }
  if (bunched && *bunched > 0 && ++*bunched % 16 != 0) {
    detail::radix_sort_by_id(keys, scratch);
    return;
  }
  uint64_t lo = ~uint64_t(0), hi = 0;
  for (const uint64_t key : keys) {
    lo = std::min(lo, key);
    hi = std::max(hi, key);
  }
  // 2^bucket_bits buckets, 1-2 per key (fewer: more left to the insertion sort; more: more
  // counters to clear and sum), over the ids lo..hi
  constexpr int kMaxBits = 10;
  const int bucket_bits = std::min(kMaxBits, 64 - __builtin_clzll(uint64_t(n)));
  const uint64_t span = (hi >> 32) - (lo >> 32);
  const int span_bits = 64 - __builtin_clzll(span | 1);
  const int shift = 32 + std::max(0, span_bits - bucket_bits);
  const uint64_t base = lo >> 32 << 32;
  const int buckets = 1 << bucket_bits;
  std::uint32_t start[(1 << kMaxBits) + 1];
  std::memset(start, 0, sizeof(std::uint32_t) * std::size_t(buckets + 1));
  for (const uint64_t key : keys) ++start[((key - base) >> shift) + 1];
  std::uint32_t crowd = 0;
  for (int b = 0; b < buckets; ++b) {
    crowd = std::max(crowd, start[b + 1]);
    start[b + 1] += start[b];
  }
  if (crowd > 8) {
    // ids bunched: the insertion sort would be quadratic
    if (bunched) *bunched = std::max(*bunched, 1u);
    detail::radix_sort_by_id(keys, scratch);
    return;
  }
  if (bunched) *bunched = 0;
  scratch.resize(n);
  uint64_t *bucketed = scratch.data();
  for (const uint64_t key : keys) bucketed[start[(key - base) >> shift]++] = key;
  // in bucket order, out of order only within a bucket
  uint64_t *out = keys.data();
  out[0] = bucketed[0];
  for (std::size_t k = 1; k < n; ++k) {
    const uint64_t key = bucketed[k];
    std::size_t m = k;
    for (; m > 0 && out[m - 1] > key; --m) out[m] = out[m - 1];
    out[m] = key;
  }
}

}  // namespace bubbly::dsmc
