#include "solver/multigrid.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bubbly::flow {
namespace {

int ceil_div(int a, int b) {
  return (a + b - 1) / b;
}

}  // namespace

GeometricMultigrid::GeometricMultigrid(MPI_Comm comm, const std::vector<IndexBox> &boxes,
                                       const std::array<int, 3> &cells,
                                       const std::array<bool, 3> &periodic, bool singular,
                                       int smoothing_sweeps, std::int64_t redundant_cells)
    : comm_(comm), periodic_(periodic), singular_(singular), sweeps_(smoothing_sweeps) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  // the boundary face beyond a high wall belongs to the cell below it (an outlet's weight)
  const std::array<bool, 3> carry{!periodic[0], !periodic[1], !periodic[2]};
  std::vector<IndexBox> level_boxes = boxes;
  std::array<int, 3> n = cells;
  std::array<std::vector<double>, 3> edges;
  for (std::size_t d = 0; d < 3; ++d)
    for (int e = 0; e <= n[d]; ++e) edges[d].push_back(e);
  for (;;) {
    Level l;
    l.cells = n;
    l.edges = edges;
    const std::int64_t total = std::int64_t(n[0]) * n[1] * n[2];
    // the finest level is the caller's partition; a coarse one small enough is held whole
    l.redundant = size > 1 && !levels_.empty() && total <= redundant_cells;
    if (l.redundant) {
      IndexBox whole;
      whole.hi = n;
      l.owned = whole;
      l.share = whole;
      l.halo = std::make_unique<HaloExchange>(MPI_COMM_SELF, std::vector<IndexBox>{whole}, n,
                                              periodic, 1, carry);
      if (!levels_.back().redundant) {
        l.share = level_boxes[std::size_t(rank)];
        l.gather = GatherPlan::over(level_boxes, n, false);
      }
    } else {
      l.owned = level_boxes[std::size_t(rank)];
      l.share = l.owned;
      l.halo = std::make_unique<HaloExchange>(comm, level_boxes, n, periodic, 1, carry);
    }
    for (std::size_t d = 0; d < 3; ++d) l.flat[d] = periodic[d] && n[d] == 1;
    const Padded &p = l.halo->layout();
    for (Field *f : {&l.w[0], &l.w[1], &l.w[2], &l.inv_diag, &l.x, &l.b, &l.r}) *f = Field(p, 0.0);
    const bool coarsen = total > kCoarsestCells;  // total > 1, so some axis has 2+ cells
    if (coarsen)
      for (int d = 0; d < 3; ++d) l.ratio[std::size_t(d)] = n[std::size_t(d)] > 1 ? 2 : 1;
    const std::array<int, 3> ratio = l.ratio;
    levels_.push_back(std::move(l));
    if (!coarsen) break;
    for (int d = 0; d < 3; ++d) {
      const int r = ratio[std::size_t(d)];
      std::vector<double> &e = edges[std::size_t(d)];
      for (int c = 0; c <= ceil_div(n[std::size_t(d)], r); ++c)
        e[std::size_t(c)] = e[std::size_t(std::min(c * r, n[std::size_t(d)]))];
      n[std::size_t(d)] = ceil_div(n[std::size_t(d)], r);
      e.resize(std::size_t(n[std::size_t(d)]) + 1);
      // coarse cell I belongs to the owner of its first fine cell r I
      for (auto &b : level_boxes) {
        b.lo[d] = ceil_div(b.lo[d], r);
        b.hi[d] = ceil_div(b.hi[d], r);
      }
    }
  }
  operand_ = Field(levels_.front().halo->layout(), 0.0);
  // the coarsest level, gathered in rank order: counts and every entry's global linear index
  // (held whole already: one "rank", this one, with every cell)
  const Level &c = levels_.back();
  coarsest_gather_ = c.redundant ? GatherPlan::over({c.owned}, c.cells, true)
                                 : GatherPlan::over(level_boxes, c.cells, false);
}

GeometricMultigrid::~GeometricMultigrid() = default;

GeometricMultigrid::GatherPlan GeometricMultigrid::GatherPlan::over(
    const std::vector<IndexBox> &boxes, const std::array<int, 3> &cells, bool local) {
  GatherPlan g;
  g.local = local;
  int displ = 0;
  for (const auto &b : boxes) {
    g.counts.push_back(int(b.cells()));
    g.displs.push_back(displ);
    displ += int(b.cells());
    coupler::for_each_cell(
        b, [&](int i, int j, int k) { g.index.push_back(i + cells[0] * (j + cells[1] * k)); });
  }
  return g;
}

void GeometricMultigrid::GatherPlan::gather(MPI_Comm comm, const std::vector<double> &mine,
                                            int per_cell, std::vector<double> &all) const {
  all.resize(std::size_t(per_cell) * index.size());
  if (local) {
    std::copy(mine.begin(), mine.end(), all.begin());
    return;
  }
  if (per_cell == 1) {
    MPI_Allgatherv(mine.data(), int(mine.size()), MPI_DOUBLE, all.data(), counts.data(),
                   displs.data(), MPI_DOUBLE, comm);
    return;
  }
  std::vector<int> c(counts), d(displs);  // (the set-up's gathers of weights only)
  for (std::size_t q = 0; q < c.size(); ++q) {
    c[q] *= per_cell;
    d[q] *= per_cell;
  }
  MPI_Allgatherv(mine.data(), int(mine.size()), MPI_DOUBLE, all.data(), c.data(), d.data(),
                 MPI_DOUBLE, comm);
}

double GeometricMultigrid::centre_distance(const Level &l, int d, int face) const {
  const std::vector<double> &e = l.edges[std::size_t(d)];
  const int n = l.cells[std::size_t(d)];
  auto centre = [&](int c) { return 0.5 * (e[std::size_t(c)] + e[std::size_t(c) + 1]); };
  if (periodic_[std::size_t(d)]) {
    const int f = face % n;
    return f == 0 ? centre(0) + (e[std::size_t(n)] - centre(n - 1)) : centre(f) - centre(f - 1);
  }
  if (face == 0) return centre(0) - e[0];
  if (face == n) return e[std::size_t(n)] - centre(n - 1);
  return centre(face) - centre(face - 1);
}

void GeometricMultigrid::update() {
  for (std::size_t li = 0; li < levels_.size(); ++li) {
    Level &l = levels_[li];
    l.halo->exchange({&l.w[0], &l.w[1], &l.w[2]});
    const Padded &p = l.halo->layout();
    const std::array<std::ptrdiff_t, 3> st{1, p.stride(1), p.stride(2)};
    coupler::for_each_cell(l.owned, [&](int i, int j, int k) {
      const std::ptrdiff_t o = std::ptrdiff_t(p.index(i, j, k));
      double diag = 0;
      for (int d = 0; d < 3; ++d) {
        const double *w = l.w[std::size_t(d)].data();
        diag += w[o] + w[o + st[std::size_t(d)]];
      }
      l.inv_diag.data()[o] = diag > 0 ? 1.0 / diag : 0.0;
    });
    if (li + 1 == levels_.size()) break;
    // coarse face weight: sum of the fine weights on the face, times D_fine / D_coarse
    Level &c = levels_[li + 1];
    for (int d = 0; d < 3; ++d) {
      const std::size_t dd = std::size_t(d);
      IndexBox faces = c.share;
      if (!faces.empty() && !periodic_[dd] && faces.hi[d] == c.cells[dd]) faces.hi[d] += 1;
      coupler::for_each_cell(faces, [&](int I, int J, int K) {
        const std::array<int, 3> C{I, J, K};
        std::array<int, 3> lo{}, hi{};
        for (std::size_t a = 0; a < 3; ++a) {
          lo[a] = C[a] * l.ratio[a];
          if (a == dd) {
            lo[a] = std::min(lo[a], l.cells[a]);
            hi[a] = lo[a] + 1;
          } else {
            hi[a] = std::min(lo[a] + l.ratio[a], l.cells[a]);
          }
        }
        double sum = 0;
        for (int k = lo[2]; k < hi[2]; ++k)
          for (int j = lo[1]; j < hi[1]; ++j)
            for (int i = lo[0]; i < hi[0]; ++i) sum += l.w[dd](i, j, k);
        c.w[dd](I, J, K) = periodic_[dd] && c.cells[dd] == 1
                               ? 0.0  // a single periodic layer couples only to itself
                               : sum * centre_distance(l, d, lo[dd]) / centre_distance(c, d, C[dd]);
      });
    }
    if (!c.gather.empty()) {
      // every share's low faces, and the face beyond a high wall where the share reaches it
      std::vector<double> mine, all;
      coupler::for_each_cell(c.share, [&](int I, int J, int K) {
        const std::array<int, 3> C{I, J, K};
        for (int d = 0; d < 3; ++d) mine.push_back(c.w[std::size_t(d)](I, J, K));
        for (int d = 0; d < 3; ++d) {
          const std::size_t dd = std::size_t(d);
          const bool wall = !periodic_[dd] && C[dd] == c.cells[dd] - 1;
          mine.push_back(wall ? c.w[dd](I + (d == 0), J + (d == 1), K + (d == 2)) : 0.0);
        }
      });
      c.gather.gather(comm_, mine, 6, all);
      for (std::size_t e = 0; e < c.gather.index.size(); ++e) {
        const int g = c.gather.index[e];
        const std::array<int, 3> C{g % c.cells[0], (g / c.cells[0]) % c.cells[1],
                                   g / (c.cells[0] * c.cells[1])};
        for (int d = 0; d < 3; ++d) {
          const std::size_t dd = std::size_t(d);
          c.w[dd](C[0], C[1], C[2]) = all[6 * e + dd];
          if (!periodic_[dd] && C[dd] == c.cells[dd] - 1)
            c.w[dd](C[0] + (d == 0), C[1] + (d == 1), C[2] + (d == 2)) = all[6 * e + 3 + dd];
        }
      }
    }
  }
  factor_coarsest();
}

void GeometricMultigrid::smooth(Level &l, int first_colour, bool x_is_zero) {
  const Padded &p = l.halo->layout();
  const std::ptrdiff_t sy = p.stride(1), sz = p.stride(2);
  // where x is read across a face: along a flat axis the cell's own value, which its image holds
  const std::ptrdiff_t xx = l.flat[0] ? 0 : 1, xy = l.flat[1] ? 0 : sy, xz = l.flat[2] ? 0 : sz;
  const double *wx = l.w[0].data(), *wy = l.w[1].data(), *wz = l.w[2].data();
  const double *id = l.inv_diag.data(), *b = l.b.data();
  double *x = l.x.data();
  for (int pass = 0; pass < 2; ++pass) {
    const int colour = first_colour ^ pass;
    // the other colour's values, as every rank layout sees them (global parity)
    if (!(x_is_zero && pass == 0)) l.halo->exchange({&l.x}, true);
    coupler::for_each_row(l.owned, [&](int j, int k) {
      const int i0 = l.owned.lo[0] + ((l.owned.lo[0] + j + k + colour) & 1);
      const std::ptrdiff_t base = std::ptrdiff_t(p.index(l.owned.lo[0], j, k)) - l.owned.lo[0];
      for (std::ptrdiff_t o = base + i0; o < base + l.owned.hi[0]; o += 2)
        x[o] = (b[o] + wx[o] * x[o - xx] + wx[o + 1] * x[o + xx] + wy[o] * x[o - xy] +
                wy[o + sy] * x[o + xy] + wz[o] * x[o - xz] + wz[o + sz] * x[o + xz]) *
               id[o];
    });
  }
}

void GeometricMultigrid::residual(Level &l) {
  l.halo->exchange({&l.x}, true);
  const Padded &p = l.halo->layout();
  const std::ptrdiff_t sy = p.stride(1), sz = p.stride(2);
  const std::ptrdiff_t xx = l.flat[0] ? 0 : 1, xy = l.flat[1] ? 0 : sy, xz = l.flat[2] ? 0 : sz;
  const double *wx = l.w[0].data(), *wy = l.w[1].data(), *wz = l.w[2].data();
  const double *b = l.b.data(), *x = l.x.data();
  double *r = l.r.data();
  coupler::for_each_row(l.owned, [&](int j, int k) {
    const std::ptrdiff_t row = std::ptrdiff_t(p.index(l.owned.lo[0], j, k));
    for (std::ptrdiff_t o = row; o < row + l.owned.extent(0); ++o) {
      const double diag = wx[o] + wx[o + 1] + wy[o] + wy[o + sy] + wz[o] + wz[o + sz];
      r[o] = b[o] - (diag * x[o] - wx[o] * x[o - xx] - wx[o + 1] * x[o + xx] - wy[o] * x[o - xy] -
                     wy[o + sy] * x[o + xy] - wz[o] * x[o - xz] - wz[o + sz] * x[o + xz]);
    }
  });
}

void GeometricMultigrid::restrict_to(Level &fine, Level &coarse) {
  // a coarse cell's second children may be the neighbour's
  if (!fine.redundant) fine.halo->exchange({&fine.r}, true);
  coupler::for_each_cell(coarse.share, [&](int I, int J, int K) {
    const std::array<int, 3> C{I, J, K};
    std::array<int, 3> lo{}, hi{};
    for (std::size_t a = 0; a < 3; ++a) {
      lo[a] = C[a] * fine.ratio[a];
      hi[a] = std::min(lo[a] + fine.ratio[a], fine.cells[a]);
    }
    double sum = 0;
    for (int k = lo[2]; k < hi[2]; ++k)
      for (int j = lo[1]; j < hi[1]; ++j)
        for (int i = lo[0]; i < hi[0]; ++i) sum += fine.r(i, j, k);
    coarse.b(I, J, K) = sum;
  });
  if (!coarse.gather.empty()) {
    std::vector<double> &mine = coarse.mine, &all = coarse.all;
    mine.clear();
    coupler::for_each_cell(coarse.share,
                           [&](int I, int J, int K) { mine.push_back(coarse.b(I, J, K)); });
    coarse.gather.gather(comm_, mine, 1, all);
    const std::array<int, 3> m = coarse.cells;
    for (std::size_t e = 0; e < coarse.gather.index.size(); ++e) {
      const int g = coarse.gather.index[e];
      coarse.b(g % m[0], (g / m[0]) % m[1], g / (m[0] * m[1])) = all[e];
    }
  }
}

void GeometricMultigrid::prolong_from(Level &coarse, Level &fine) {
  // a fine rank's first parent may be the neighbour's
  if (!coarse.redundant) coarse.halo->exchange({&coarse.x}, true);
  const std::array<int, 3> r = fine.ratio;
  coupler::for_each_cell(fine.owned, [&](int i, int j, int k) {
    fine.x(i, j, k) += coarse.x(i / r[0], j / r[1], k / r[2]);
  });
}

void GeometricMultigrid::cycle(std::size_t level) {
  Level &l = levels_[level];
  if (level + 1 == levels_.size()) {
    solve_coarsest();
    return;
  }
  l.x.fill(0.0);
  for (int s = 0; s < sweeps_; ++s) smooth(l, 0, s == 0);
  residual(l);
  restrict_to(l, levels_[level + 1]);
  cycle(level + 1);
  prolong_from(levels_[level + 1], l);
  for (int s = 0; s < sweeps_; ++s) smooth(l, 1, false);
}

void GeometricMultigrid::apply(const double *in, double *out) {
  Level &f = levels_.front();
  std::size_t q = 0;
  coupler::for_each_cell(f.owned, [&](int i, int j, int k) { f.b(i, j, k) = in[q++]; });
  cycle(0);
  q = 0;
  coupler::for_each_cell(f.owned, [&](int i, int j, int k) { out[q++] = f.x(i, j, k); });
}

double GeometricMultigrid::multiply(const double *in, double *out) {
  Level &f = levels_.front();
  const Padded &p = f.halo->layout();
  std::size_t q = 0;
  coupler::for_each_row(f.owned, [&](int j, int k) {
    double *row = &operand_(f.owned.lo[0], j, k);
    for (int i = 0; i < f.owned.extent(0); ++i) row[i] = in[q++];
  });
  f.halo->exchange({&operand_}, true);
  const std::ptrdiff_t sy = p.stride(1), sz = p.stride(2);
  const std::ptrdiff_t xx = f.flat[0] ? 0 : 1, xy = f.flat[1] ? 0 : sy, xz = f.flat[2] ? 0 : sz;
  const double *wx = f.w[0].data(), *wy = f.w[1].data(), *wz = f.w[2].data();
  const double *x = operand_.data();
  double dot = 0;
  q = 0;
  coupler::for_each_row(f.owned, [&](int j, int k) {
    const std::ptrdiff_t row = std::ptrdiff_t(p.index(f.owned.lo[0], j, k));
    for (std::ptrdiff_t o = row; o < row + f.owned.extent(0); ++o, ++q) {
      const double diag = wx[o] + wx[o + 1] + wy[o] + wy[o + sy] + wz[o] + wz[o + sz];
      out[q] = diag * x[o] - wx[o] * x[o - xx] - wx[o + 1] * x[o + xx] - wy[o] * x[o - xy] -
               wy[o + sy] * x[o + xy] - wz[o] * x[o - xz] - wz[o + sz] * x[o + xz];
      dot += x[o] * out[q];
    }
  });
  return dot;
}

void GeometricMultigrid::factor_coarsest() {
  // every rank gathers the six face weights of every coarsest cell and factors the same matrix
  Level &c = levels_.back();
  const Padded &p = c.halo->layout();
  const std::array<std::ptrdiff_t, 3> st{1, p.stride(1), p.stride(2)};
  std::vector<double> mine;
  coupler::for_each_cell(c.owned, [&](int i, int j, int k) {
    const std::ptrdiff_t o = std::ptrdiff_t(p.index(i, j, k));
    for (std::size_t d = 0; d < 3; ++d) {
      mine.push_back(c.w[d].data()[o]);
      mine.push_back(c.w[d].data()[o + st[d]]);
    }
  });
  const std::size_t n = coarsest_gather_.index.size();
  std::vector<double> all;
  coarsest_gather_.gather(comm_, mine, 6, all);
  std::vector<double> &a = cholesky_;
  a.assign(n * n, 0.0);
  const std::array<int, 3> m = c.cells;
  for (std::size_t e = 0; e < n; ++e) {
    const int g = coarsest_gather_.index[e];
    const std::array<int, 3> at{g % m[0], (g / m[0]) % m[1], g / (m[0] * m[1])};
    for (std::size_t d = 0; d < 3; ++d)
      for (int side = 0; side < 2; ++side) {
        const double w = all[6 * e + 2 * d + std::size_t(side)];
        a[std::size_t(g) * n + std::size_t(g)] += w;
        std::array<int, 3> nb = at;
        nb[d] += side == 0 ? -1 : 1;
        if (nb[d] < 0 || nb[d] >= m[d]) {
          if (!periodic_[d]) continue;  // a boundary face: diagonal only (outlet) or nothing
          nb[d] = (nb[d] + m[d]) % m[d];
        }
        const int h = nb[0] + m[0] * (nb[1] + m[1] * nb[2]);
        a[std::size_t(g) * n + std::size_t(h)] -= w;
      }
  }
  if (singular_) {
    // A + sigma 1 1^T is regular, and for a right side of zero sum its solution is the one of
    // A with zero sum: the solve the projected CG wants
    double trace = 0;
    for (std::size_t e = 0; e < n; ++e) trace += a[e * n + e];
    const double sigma = trace > 0 ? trace / double(n * n) : 1.0;
    for (double &v : a) v += sigma;
  }
  for (std::size_t j = 0; j < n; ++j) {  // Cholesky, lower triangle in place
    double d = a[j * n + j];
    for (std::size_t k = 0; k < j; ++k) d -= a[j * n + k] * a[j * n + k];
    if (!(d > 0))
      throw std::runtime_error("multigrid: coarsest operator not positive definite (pivot " +
                               std::to_string(d) + ")");
    a[j * n + j] = std::sqrt(d);
    for (std::size_t i = j + 1; i < n; ++i) {
      double s = a[i * n + j];
      for (std::size_t k = 0; k < j; ++k) s -= a[i * n + k] * a[j * n + k];
      a[i * n + j] = s / a[j * n + j];
    }
  }
  gathered_.resize(n);
  solution_.resize(n);
}

void GeometricMultigrid::solve_coarsest() {
  Level &c = levels_.back();
  std::vector<double> &mine = coarsest_mine_;
  mine.clear();
  coupler::for_each_cell(c.owned, [&](int i, int j, int k) { mine.push_back(c.b(i, j, k)); });
  coarsest_gather_.gather(comm_, mine, 1, gathered_);
  const std::size_t n = gathered_.size();
  std::vector<double> &y = solution_;
  for (std::size_t e = 0; e < n; ++e) y[std::size_t(coarsest_gather_.index[e])] = gathered_[e];
  const std::vector<double> &a = cholesky_;
  for (std::size_t i = 0; i < n; ++i) {  // L y = b
    double s = y[i];
    for (std::size_t k = 0; k < i; ++k) s -= a[i * n + k] * y[k];
    y[i] = s / a[i * n + i];
  }
  for (std::size_t i = n; i-- > 0;) {  // L^T x = y
    double s = y[i];
    for (std::size_t k = i + 1; k < n; ++k) s -= a[k * n + i] * y[k];
    y[i] = s / a[i * n + i];
  }
  const std::array<int, 3> m = c.cells;
  c.x.fill(0.0);
  coupler::for_each_cell(c.owned, [&](int i, int j, int k) {
    c.x(i, j, k) = y[std::size_t(i + m[0] * (j + m[1] * k))];
  });
}

}  // namespace bubbly::flow
