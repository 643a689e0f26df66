// The uniform Cartesian grid both programs agree on at start-up: cell counts, origin, spacing.
#pragma once

#include <array>
#include <cmath>

#include "bubbly/coupler/box.h"

namespace bubbly::coupler {

struct GridSpec {
  std::array<int, 3> cells{1, 1, 1};
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> spacing{1, 1, 1};
  // periodic axes: a box may reach past the grid there (its cells beyond are images)
  std::array<bool, 3> periodic{false, false, false};

  IndexBox all() const {
    IndexBox b;
    b.hi = cells;
    return b;
  }
  // Index of the cell holding coordinate x along d; may lie outside [0, cells[d]).
  int cell_index(int d, double x) const { return int(std::floor((x - origin[d]) / spacing[d])); }
  // Cells whose extent meets [lo, hi], widened by `halo` cells, clipped to the grid along
  // the axes that are not periodic.
  IndexBox cells_touching(const std::array<double, 3> &lo, const std::array<double, 3> &hi,
                          int halo) const {
    IndexBox b;
    for (int d = 0; d < 3; ++d) {
      b.lo[d] = cell_index(d, lo[d]) - halo;
      b.hi[d] = cell_index(d, hi[d]) + 1 + halo;
      if (!periodic[std::size_t(d)]) {
        b.lo[d] = std::max(0, b.lo[d]);
        b.hi[d] = std::min(cells[d], b.hi[d]);
      }
      if (b.hi[d] < b.lo[d]) b.hi[d] = b.lo[d];
    }
    return b;
  }
  // The grid cell an index stands for: itself, or its image inside the grid on a periodic axis.
  int wrap(int d, int i) const {
    if (!periodic[std::size_t(d)]) return i;
    const int n = cells[d];
    return ((i % n) + n) % n;
  }
};

}  // namespace bubbly::coupler
