// Cell-indexed arrays over a rank's box widened by halo layers, addressed by global (i, j, k).
// Staggered components share the layout: u(i, j, k) is the x-face on the low side of cell
// (i, j, k), at x = x0 + i dx (likewise v, w), so one halo pattern serves every field.
#pragma once

#include <cstddef>
#include <vector>

#include "bubbly/coupler/box.h"

namespace bubbly::flow {

using coupler::IndexBox;

struct Padded {
  IndexBox owned;  // cells this rank owns
  IndexBox box;    // owned widened by `halo` layers on every side (may reach past the domain)
  int halo = 0;
  Padded() = default;
  Padded(const IndexBox &own, int h) : owned(own), halo(h) {
    box = own;
    for (int d = 0; d < 3; ++d) {
      box.lo[d] -= h;
      box.hi[d] += h;
    }
  }
  std::size_t size() const { return std::size_t(box.cells()); }
  std::ptrdiff_t stride(int d) const {
    return d == 0 ? 1 : d == 1 ? box.extent(0) : std::ptrdiff_t(box.extent(0)) * box.extent(1);
  }
  std::size_t index(int i, int j, int k) const { return std::size_t(box.offset(i, j, k)); }
};

class Field {
 public:
  Field() = default;
  explicit Field(const Padded &p, double value = 0.0) : layout_(p), data_(p.size(), value) {}
  double &operator()(int i, int j, int k) { return data_[layout_.index(i, j, k)]; }
  double operator()(int i, int j, int k) const { return data_[layout_.index(i, j, k)]; }
  double *data() { return data_.data(); }
  const double *data() const { return data_.data(); }
  const Padded &layout() const { return layout_; }
  void fill(double v) { std::fill(data_.begin(), data_.end(), v); }

 private:
  Padded layout_;
  std::vector<double> data_;
};

}  // namespace bubbly::flow
