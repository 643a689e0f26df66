// An allocator for the DSMC's large scope arrays (the partner lists of every bubble: ~60 MB
// for 10^5 bubbles at a fraction of 0.3), free of LAMMPS. A proposal reads one random partner
// of a random scope, so with 4 KiB pages nearly every read misses the TLB as well as the
// caches; blocks of a few MiB and more are placed on 2 MiB boundaries and offered to the
// kernel's transparent huge pages (madvise: harmless where they are off or always on).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <new>

namespace bubbly::dsmc {

template <class T>
struct HugePageAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t(2) << 20;
  static constexpr std::size_t kThreshold = std::size_t(4) << 20;  // below: the usual heap
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U> &) {}
  T *allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kThreshold) return static_cast<T *>(::operator new(bytes));
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void *p = nullptr;
    if (posix_memalign(&p, kHugePage, rounded) != 0) throw std::bad_alloc();
    madvise(p, rounded, MADV_HUGEPAGE);  // advice only: a refusal leaves ordinary pages
    return static_cast<T *>(p);
  }
  void deallocate(T *p, std::size_t n) {
    if (n * sizeof(T) < kThreshold)
      ::operator delete(p);
    else
      std::free(p);
  }
};
template <class T, class U>
bool operator==(const HugePageAllocator<T> &, const HugePageAllocator<U> &) {
  return true;
}
template <class T, class U>
bool operator!=(const HugePageAllocator<T> &, const HugePageAllocator<U> &) {
  return false;
}

}  // namespace bubbly::dsmc
