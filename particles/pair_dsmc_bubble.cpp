// pair style dsmc/bubble: see doc/pair_dsmc_bubble.md.
#include "pair_dsmc_bubble.h"

#include <algorithm>
#include <cmath>

#include "atom.h"
#include "dsmc/sort_keys.h"
#include "error.h"
#include "force.h"
#include "keywords.h"
#include "memory.h"
#include "utils.h"

using namespace LAMMPS_NS;

PairDSMCBubble::PairDSMCBubble(LAMMPS *lmp_) : Pair(lmp_) {
  single_enable = 0;
  restartinfo = 0;
}

PairDSMCBubble::~PairDSMCBubble() {
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    memory->destroy(e_);
  }
}

void PairDSMCBubble::compute(int eflag, int vflag) {
  ev_init(eflag, vflag);  // no forces: collisions are events, done by fix dsmc/bubble
}

void PairDSMCBubble::allocate() {
  allocated = 1;
  const int n = atom->ntypes;
  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");
  memory->create(e_, n + 1, n + 1, "pair:restitution");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;
}

void PairDSMCBubble::settings(int narg, char **arg) {
  bubbly::lammps::Keywords kw(lmp, "pair_style dsmc/bubble", narg, arg, 0,
                              "pair_style dsmc/bubble Rs, Rs the searching-scope radius");
  kw.argument("Rs");
  cut_global = kw.positive();
  kw.done();
}

void PairDSMCBubble::coeff(int narg, char **arg) {
  bubbly::lammps::Keywords kw(lmp, "pair_coeff dsmc/bubble", narg, arg, 0,
                              "pair_coeff I J e, e the restitution coefficient in [0, 1]");
  kw.argument("I");
  const char *types_i = kw.value();
  kw.argument("J");
  const char *types_j = kw.value();
  kw.argument("restitution");
  const double e = kw.between(0.0, 1.0);
  kw.done();
  if (!allocated) allocate();
  int ilo, ihi, jlo, jhi;
  utils::bounds(FLERR, types_i, 1, atom->ntypes, ilo, ihi, error);
  utils::bounds(FLERR, types_j, 1, atom->ntypes, jlo, jhi, error);
  int count = 0;
  for (int i = ilo; i <= ihi; i++)
    for (int j = std::max(jlo, i); j <= jhi; j++) {
      e_[i][j] = e;
      setflag[i][j] = 1;
      count++;
    }
  if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients");
}

void PairDSMCBubble::init_style() {
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR,
               "Pair dsmc/bubble requires atom attributes radius and rmass (atom_style sphere)");
  // the largest bubble must fit its own scope, or the scope density is meaningless
  double rmax = 0;
  for (int i = 0; i < atom->nlocal; i++) rmax = std::max(rmax, atom->radius[i]);
  double rmax_all = 0;
  MPI_Allreduce(&rmax, &rmax_all, 1, MPI_DOUBLE, MPI_MAX, world);
  if (cut_global < 2.0 * rmax_all)
    error->all(FLERR, fmt::format("Pair dsmc/bubble: the searching scope Rs = {} is below the "
                                  "largest bubble diameter {}; use Rs >= a few diameters",
                                  cut_global, 2.0 * rmax_all));
  // no LAMMPS neighbour list: the scopes need only the bubbles within Rs (the neighbor skin
  // still sets the ghost cut-off and the reneighbouring), found on bins of their own, which
  // visits about a third of the pairs a list of radius Rs + skin would hold
}

double PairDSMCBubble::init_one(int i, int j) {
  if (setflag[i][j] == 0) {
    if (setflag[j][i] == 0)
      error->all(FLERR, fmt::format("Pair dsmc/bubble: no pair_coeff for types {} {}", i, j));
    e_[i][j] = e_[j][i];
  }
  e_[j][i] = e_[i][j];
  return cut_global;
}

void PairDSMCBubble::bin_atoms(int groupbit, double radius) {
  // cells of at least R / 3, stretched to fill the bounding box of the binned atoms (a scope
  // reads ~2.5x its partners, against ~4x with cells of R / 2; a dense box's DSMC 4 % faster);
  // coarser when the box is so dilute that the cells would outnumber the atoms by far
  radius_ = radius > 0 ? radius : cut_global;
  static_assert(sizeof(tagint) <= 4, "scope keys hold the id in 32 bits (LAMMPS_SMALLBIG)");
  double **x = atom->x;
  const int *mask = atom->mask;
  const int nall = atom->nlocal + atom->nghost;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  int nbinned = 0;
  for (int q = 0; q < nall; ++q) {
    if (!(mask[q] & groupbit)) continue;
    ++nbinned;
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], x[q][d]);
      hi[d] = std::max(hi[d], x[q][d]);
    }
  }
  double target = radius_ / 3.0;
  if (nbinned > 0) {
    double volume = 1;
    for (int d = 0; d < 3; ++d) volume *= std::max(hi[d] - lo[d], target);
    // at most about 8 cells per atom (plus a margin for tiny systems)
    const double cells = volume / (target * target * target);
    const double limit = 8.0 * nbinned + 4096.0;
    if (cells > limit) target *= std::cbrt(cells / limit);
  } else {
    for (int d = 0; d < 3; ++d) lo[d] = hi[d] = 0;
  }
  long long total = 1;
  for (int d = 0; d < 3; ++d) {
    const double extent = hi[d] - lo[d];
    nbins_[d] = std::max(1, int(extent / target));
    bin_lo_[d] = lo[d];
    bin_size_[d] = extent > 0 ? extent / nbins_[d] : target;
    if (bin_size_[d] < target) bin_size_[d] = target;  // rounding: never below R / 3
    reach_[d] = std::min(kMaxReach, int(std::ceil(radius_ / bin_size_[d])));
    total *= nbins_[d];
  }
  // the rows of cells (dy, dz) and their reach in x whose nearest points can lie within R of
  // a point of the centre cell: the gap along d between cells k apart is (|k| - 1) h_d
  auto gap = [&](int d, int k) { return std::max(0, std::abs(k) - 1) * bin_size_[d]; };
  // (with a margin: an atom on a cell face may be binned to either side by rounding)
  const double rs2 = radius_ * radius_ * (1 + 1e-9);
  stencil_rows_.clear();
  for (int dz = -reach_[2]; dz <= reach_[2]; ++dz)
    for (int dy = -reach_[1]; dy <= reach_[1]; ++dy) {
      const double g2 = gap(1, dy) * gap(1, dy) + gap(2, dz) * gap(2, dz);
      if (g2 >= rs2) continue;
      int rx = 0;
      while (rx < reach_[0] && g2 + gap(0, rx + 1) * gap(0, rx + 1) < rs2) ++rx;
      stencil_rows_.push_back(StencilRow{dy, dz, rx});
    }
  atom_bin_.resize(std::size_t(nall));
  bin_start_.assign(std::size_t(total + 1), 0);
  for (int q = 0; q < nall; ++q) {
    if (!(mask[q] & groupbit)) {
      atom_bin_[std::size_t(q)] = -1;
      continue;
    }
    int b[3];
    for (int d = 0; d < 3; ++d)
      b[d] = std::min(nbins_[d] - 1, std::max(0, int((x[q][d] - bin_lo_[d]) / bin_size_[d])));
    const int cell = (b[2] * nbins_[1] + b[1]) * nbins_[0] + b[0];
    atom_bin_[std::size_t(q)] = cell;
    ++bin_start_[std::size_t(cell) + 1];
  }
  for (long long c = 0; c < total; ++c)
    bin_start_[std::size_t(c + 1)] += bin_start_[std::size_t(c)];
  binned_.resize(std::size_t(nbinned));
  std::vector<int> fill(bin_start_.begin(), bin_start_.end() - 1);
  for (int q = 0; q < nall; ++q) {
    const int cell = atom_bin_[std::size_t(q)];
    if (cell < 0) continue;
    const auto k = std::size_t(fill[std::size_t(cell)]++);
    for (int d = 0; d < 3; ++d) binned_[k].x[d] = x[q][d];
    binned_[k].key = uint64_t(uint32_t(atom->tag[q])) << 32 | uint32_t(q);
  }
}

void PairDSMCBubble::scope_of(int i, std::vector<uint64_t> &keys, double inner_radius) const {
  // the stencil rows of i's cell: for each (y, z) row, one contiguous range of binned atoms
  const double *xi = atom->x[i];
  const tagint ti = atom->tag[i];
  const double rs2 = radius_ * radius_;
  const double inner2 = inner_radius < 0 ? -1.0 : inner_radius * inner_radius;
  int b[3];
  for (int d = 0; d < 3; ++d)
    b[d] = std::min(nbins_[d] - 1, std::max(0, int((xi[d] - bin_lo_[d]) / bin_size_[d])));
  const int x0 = std::max(0, b[0] - reach_[0]), x1 = std::min(nbins_[0] - 1, b[0] + reach_[0]);
  std::size_t n = 0;
  const BinnedAtom *binned = binned_.data();
  const uint64_t own = uint64_t(uint32_t(ti)) << 32;
  const int *start = bin_start_.data();
  const double xi0 = xi[0], xi1 = xi[1], xi2 = xi[2];
  // each row is cut to the cells within R of i itself, not of i's cell: the gap from i to the
  // row's cells in y and z leaves a half-width w in x, and only the cells x_i +- w are read (a
  // scope then reads ~2x its partners, against ~3x for the cell's stencil). In cell units, with
  // margins that keep every atom the distance test below would take: an atom of the row within
  // R lies within w of x_i, and the binning of its x is monotone
  const double wide2 = rs2 * (1 + 1e-9);
  double gap2[2][kMaxReach * 2 + 1];  // the squared gaps from i to the rows dy and dz away
  for (int d = 1; d < 3; ++d)
    for (int k = -reach_[d]; k <= reach_[d]; ++k) {
      const double g = std::max({0.0, bin_lo_[d] + (b[d] + k) * bin_size_[d] - xi[d],
                                 xi[d] - (bin_lo_[d] + (b[d] + k + 1) * bin_size_[d])});
      gap2[d - 1][k + reach_[d]] = g * g;
    }
  const double u0 = (xi0 - bin_lo_[0]) / bin_size_[0], per_cell = (1 + 1e-9) / bin_size_[0];
  // (floor without a library call: the cell units stay far inside an int's range)
  const auto floor_int = [](double u) { return int(u) - (u < int(u)); };
  // the ranges of all rows first: their roots then overlap rather than each waiting for the
  // last row's distances
  int ranges[2 * kMaxRows];
  int nranges = 0;
  for (const auto &r : stencil_rows_) {
    const int cy = b[1] + r.dy, cz = b[2] + r.dz;
    if (cy < 0 || cy >= nbins_[1] || cz < 0 || cz >= nbins_[2]) continue;
    const double left2 = wide2 - gap2[0][r.dy + reach_[1]] - gap2[1][r.dz + reach_[2]];
    if (left2 <= 0) continue;
    const double w = std::sqrt(left2) * per_cell + 1e-9;
    const int row = (cz * nbins_[1] + cy) * nbins_[0];
    ranges[2 * nranges] = row + std::max(std::max(x0, b[0] - r.reach_x), floor_int(u0 - w));
    ranges[2 * nranges + 1] =
        row + std::min(std::min(x1, b[0] + r.reach_x), floor_int(u0 + w)) + 1;
    nranges += ranges[2 * nranges + 1] > ranges[2 * nranges];
  }
  for (int q = 0; q < nranges; ++q) {
    const int k0 = start[ranges[2 * q]], k1 = start[ranges[2 * q + 1]];
    if (keys.size() < n + std::size_t(k1 - k0)) keys.resize(2 * (n + std::size_t(k1 - k0)));
    uint64_t *out = keys.data();
    for (int k = k0; k < k1; ++k) {
      const BinnedAtom &a = binned[k];
      // the same arithmetic as a list of pairs would use, so the same pairs at the edge;
      // written without a branch, as about half the candidates are out of reach
      const double dx = a.x[0] - xi0, dy = a.x[1] - xi1, dz = a.x[2] - xi2;
      const double r2 = dx * dx + dy * dy + dz * dz;
      out[n] = a.key | (r2 < inner2 ? kInner : 0);
      n += std::size_t((r2 < rs2) & ((a.key >> 32) != (own >> 32)));
    }
  }
  keys.resize(n);
  bubbly::dsmc::sort_by_id(keys, sort_scratch_, &sort_bunched_);
}
