// The map between bubbles and grid cells that the polynomial filter defines (seed §3.2,
// polynomial_filter.h): a bubble's stencil (its cells and weights along each axis; the 3D
// weight is their product), the gather of cell values at a bubble (the liquid's fields the
// closures need), and the scatter of a bubble's share onto cells (its force on the liquid at
// every bubble step, its gas volume at the end of a flow step). Gather and scatter use the same
// weights, so they are adjoint: sum over cells of scatter(q) g = q gather(g) for any g, and a
// scatter conserves its total. Free of LAMMPS and MPI (coupler's grid and fixed-point sums
// only); fix bubble/couple calls it, tests/unit/test_mapping.cpp checks it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "bubbly/coupler/box.h"
#include "bubbly/coupler/fixed_sum.h"
#include "bubbly/coupler/grid.h"
#include "filter/polynomial_filter.h"

namespace bubbly::filter {

struct Stencil {
  int count[3];
  int cell[3][kMaxCellsPerAxis];  // global indices; beyond a periodic end: the images' indices
  double weight[3][kMaxCellsPerAxis];
};

// the stencil of a bubble at x with the filter half-width n
inline void make_stencil(const double x[3], const coupler::GridSpec &g, double n, Stencil &st) {
  for (int d = 0; d < 3; ++d)
    st.count[d] = axis_weights(x[d], g.origin[d], g.spacing[d], g.cells[d], n, st.cell[d],
                               st.weight[d], g.periodic[std::size_t(d)]);
}

// the first axis along which the stencil leaves `box`, or -1
inline int stencil_outside(const Stencil &st, const coupler::IndexBox &box) {
  for (int d = 0; d < 3; ++d)
    if (st.cell[d][0] < box.lo[d] || st.cell[d][st.count[d] - 1] >= box.hi[d]) return d;
  return -1;
}

namespace detail {
// sum[c] += w * field_c over the stencil for c < n, n = NC when NC > 0 (known at compile time,
// so that the sums can stay in registers), else nc; a cell's record is `stride` values
template <int NC>
void accumulate(const Stencil &st, const coupler::IndexBox &box, const double *by_cell,
                std::size_t stride, int nc, double *sum) {
  const std::size_t n = NC > 0 ? std::size_t(NC) : std::size_t(nc);
  for (int a = 0; a < st.count[2]; ++a)
    for (int b = 0; b < st.count[1]; ++b) {
      const double wzy = st.weight[2][a] * st.weight[1][b];
      const double *row =
          by_cell + std::size_t(box.offset(st.cell[0][0], st.cell[1][b], st.cell[2][a])) * stride;
      for (int q = 0; q < st.count[0]; ++q) {
        const double w = wzy * st.weight[0][q];
        // the cells of one row along x are consecutive: cell[0][q] = cell[0][0] + q
        const double *cell = row + std::size_t(st.cell[0][q] - st.cell[0][0]) * stride;
        for (std::size_t c = 0; c < n; ++c) sum[c] += w * cell[c];
      }
    }
}

// component counts up to this one get a compile-time gather (fix bubble/couple sends 13):
// local sums instead of adding through `values` (which may alias the fields) at every cell,
// the same additions in the same order, so the same bits
constexpr int kUnrolledComponents = 16;

template <int NC>
bool gather_unrolled(const Stencil &st, const coupler::IndexBox &box, const double *by_cell,
                     std::size_t stride, int nc, double *values) {
  if constexpr (NC == 0) {
    return false;
  } else {
    if (nc != NC) return gather_unrolled<NC - 1>(st, box, by_cell, stride, nc, values);
    double sum[NC];
    for (int c = 0; c < NC; ++c) sum[c] = 0.0;
    accumulate<NC>(st, box, by_cell, stride, nc, sum);
    for (int c = 0; c < NC; ++c) values[c] = sum[c];
    return true;
  }
}
}  // namespace detail

// values[c] = sum of w * field_c over the stencil, c < nc, from fields stored cell-major over
// `box` (the nc components of a cell together, first in a record of `stride` >= nc values)
inline void gather(const Stencil &st, const coupler::IndexBox &box, const double *by_cell, int nc,
                   double *values, std::size_t stride = 0) {
  if (stride == 0) stride = std::size_t(nc);
  if (detail::gather_unrolled<detail::kUnrolledComponents>(st, box, by_cell, stride, nc, values))
    return;
  for (int c = 0; c < nc; ++c) values[c] = 0.0;
  detail::accumulate<0>(st, box, by_cell, stride, nc, values);
}

// a record of `stride` values per cell of a box, a cell's values side by side: fix
// bubble/couple keeps the liquid's fields a bubble gathers and the force sums it scatters in
// one record, so that the scatter after a gather at the same place finds its cache lines loaded
struct CellRecords {
  coupler::IndexBox box;
  std::size_t stride = 0;
  std::vector<double> data;
  void resize(const coupler::IndexBox &b, std::size_t values_per_cell) {
    box = b;
    stride = values_per_cell;
    data.assign(stride * std::size_t(b.cells()), 0.0);
  }
  double *at(int i, int j, int k) { return &data[stride * std::size_t(box.offset(i, j, k))]; }
  const double *at(int i, int j, int k) const {
    return &data[stride * std::size_t(box.offset(i, j, k))];
  }
};
// three values per cell (a CellRecords of stride 3)
struct CellVectors : CellRecords {
  void resize(const coupler::IndexBox &b) { CellRecords::resize(b, 3); }
};

// sums.at(cell)[offset + c] += w f[c] over the stencil, c < 3
inline void scatter3(const Stencil &st, const double f[3], CellRecords &sums, std::size_t offset = 0) {
  for (int a = 0; a < st.count[2]; ++a)
    for (int b = 0; b < st.count[1]; ++b) {
      const double wzy = st.weight[2][a] * st.weight[1][b];
      double *row = sums.at(st.cell[0][0], st.cell[1][b], st.cell[2][a]) + offset;
      for (int q = 0; q < st.count[0]; ++q) {
        const double w = wzy * st.weight[0][q];
        double *cell = row + sums.stride * std::size_t(st.cell[0][q] - st.cell[0][0]);
        for (int c = 0; c < 3; ++c) cell[c] += w * f[c];
      }
    }
}

// deposits.at(component) += q w per cell in fixed point (exact sums in any order: every layout
// deposits the same bits, fixed_sum.h), and each q w added to `total` in floating point. Throws
// std::range_error when a share does not fit the fixed-point range.
template <class FixedStore>
void scatter_fixed(const Stencil &st, double q, int component, FixedStore &deposits,
                   double &total) {
  for (int a = 0; a < st.count[2]; ++a)
    for (int b = 0; b < st.count[1]; ++b)
      for (int k = 0; k < st.count[0]; ++k) {
        const double v = q * st.weight[2][a] * st.weight[1][b] * st.weight[0][k];
        deposits.at(component, st.cell[0][k], st.cell[1][b], st.cell[2][a]) += coupler::to_fixed(v);
        total += v;
      }
}

// sum of the squared 3D weights over the cell volume: the fraction of a bubble's own deposit
// that its gather sees again, per unit of its volume (1/m^3); tends to (5 / 7)^3 / (n_x n_y n_z)
// on fine grids (the integral of the kernel's square is 5 / (7 n))
inline double self_fraction_per_volume(const Stencil &st, const coupler::GridSpec &g) {
  double product = 1.0;
  for (int d = 0; d < 3; ++d) {
    double sum = 0;
    for (int q = 0; q < st.count[d]; ++q) sum += st.weight[d][q] * st.weight[d][q];
    product *= sum / g.spacing[d];
  }
  return product;
}

}  // namespace bubbly::filter
