// Geometric multigrid V-cycle for the pressure equation -div(w grad phi) = b on the cell grid
// (the 7-point operator of PressureSolver), used as the CG preconditioner in place of AMG.
//
// Why: on the structured grid the hierarchy is known, so the coarse operators are sums of face
// weights (no Galerkin triple products) and rebuilding them when the liquid fraction changes,
// every coupled step, costs a few passes over the grid instead of an AMG set-up.
//
// How: coarse cell I holds the fine cells r I .. r I + r - 1 (r = 2 per axis while the axis has
// more than one cell; the last coarse cell of an odd axis holds one) in global indices, and
// belongs to the owner of its first fine cell, so every level's partition follows from the
// fine boxes and the arithmetic does not depend on the rank layout. The coarse face weight is
// the sum of the fine weights on that face times D_fine / D_coarse, the ratio of the distances
// between the cell centres across it (to the boundary for a boundary face): the rediscretised
// operator, since the Galerkin one with piecewise-constant transfer is D_c / D_f (2 for whole
// cells) times too stiff, and a coarse correction that strong or weaker diverges or stalls (an
// odd axis's one-child end cell has D = 1.5 or 0.5 fine cells, not 2 or 1).
// Smoothing: two red-black Gauss-Seidel sweeps by global parity, symmetric (red-black before,
// black-red after; on the 64^3 cavity one sweep took 14 CG iterations, two 6, three 5), so the
// cycle is a symmetric operator, as CG needs. Restriction sums the children, prolongation copies
// the parent. The coarsest level (at most kCoarsestCells) is gathered on every rank and solved by a
// dense Cholesky factor (with the constants added where the operator is singular). Boundary faces
// carry their Dirichlet weight (outlets) or 0 (walls): the ghost values there stay 0.
// Coarse levels of at most kRedundantCells on more than one rank are held whole by every rank:
// their smoothing, residuals and transfers then need no halo exchange (a V-cycle made ~35 of
// them on the T1 column at 2 ranks, most on levels of a few hundred cells), only one gather of
// the right side where the cycle reaches the first such level. The arithmetic is that of the
// distributed level (red-black updates read only the other colour; sums run in the same order),
// so the cycle gives the same bits either way.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <array>
#include <memory>
#include <vector>

#include "grid/field.h"
#include "grid/halo.h"

namespace bubbly::flow {

class GeometricMultigrid {
 public:
  static constexpr std::int64_t kCoarsestCells = 256;
  static constexpr std::int64_t kRedundantCells = 4096;

  GeometricMultigrid(MPI_Comm comm, const std::vector<IndexBox> &boxes,
                     const std::array<int, 3> &cells, const std::array<bool, 3> &periodic,
                     bool singular, int smoothing_sweeps = 2,
                     std::int64_t redundant_cells = kRedundantCells);
  ~GeometricMultigrid();

  // Fine face weights (1/h^2 included): weight(d)(i, j, k) on the low d-face of cell (i, j, k),
  // to be filled for the owned cells and, for those next to a non-periodic high boundary, the
  // boundary face beyond them (index cells[d]). Then update().
  Field &weight(int d) { return levels_.front().w[std::size_t(d)]; }
  // Builds diagonals, the coarse weights and the coarsest factor from weight(d).
  void update();
  // out = one V-cycle applied to in (zero initial guess); both in owned-box storage order.
  void apply(const double *in, double *out);
  // out = A in, the fine operator the cycle smooths (the pressure solver's matrix), over the
  // owned cells in owned-box order; returns this rank's part of in . out (CG's p . A p).
  double multiply(const double *in, double *out);

  int levels() const { return int(levels_.size()); }
  int redundant_levels() const {
    return int(
        std::count_if(levels_.begin(), levels_.end(), [](const Level &l) { return l.redundant; }));
  }
  std::array<int, 3> coarsest_cells() const { return levels_.back().cells; }

 private:
  // every rank's cells of a level (their boxes, in rank order) gathered on every rank: counts and
  // displacements per rank and each gathered cell's global linear index; `local` when one rank
  // holds them all (a level held whole), so that the gather is a copy
  struct GatherPlan {
    std::vector<int> counts, displs, index;
    bool local = false;
    static GatherPlan over(const std::vector<IndexBox> &boxes, const std::array<int, 3> &cells,
                           bool local);
    bool empty() const { return counts.empty(); }
    // `per_cell` values of each of this rank's cells (in for_each_cell order) into `all`, in
    // gather order
    void gather(MPI_Comm comm, const std::vector<double> &mine, int per_cell,
                std::vector<double> &all) const;
  };
  struct Level {
    std::array<int, 3> cells{};
    std::array<int, 3> ratio{1, 1, 1};         // to the next coarser level
    std::array<std::vector<double>, 3> edges;  // cell boundaries along each axis, fine cells
    IndexBox owned;
    std::unique_ptr<HaloExchange> halo;
    // periodic axes one cell thick: a cell's neighbours along them are its own images, so the
    // smoother and the residual read the cell itself (the same bits) and skip their exchange
    std::array<bool, 3> flat{};
    std::array<Field, 3> w;
    Field inv_diag, x, b, r;
    // held whole by every rank (owned is the whole grid, halo is this rank's alone)
    bool redundant = false;
    // the cells whose weights and right side this rank restricts from the finer level: owned,
    // or at the first redundant level its part of the distributed partition, which `gather`
    // then gives to every rank
    IndexBox share;
    GatherPlan gather;
    std::vector<double> mine, all;  // the restriction's gather, kept between V-cycles
  };
  // distance between the centres of the cells on both sides of face `face` along d (of the
  // cell and the boundary at a non-periodic end), in fine cells
  double centre_distance(const Level &l, int d, int face) const;
  void smooth(Level &l, int first_colour, bool x_is_zero);
  void residual(Level &l);
  void restrict_to(Level &fine, Level &coarse);
  void prolong_from(Level &coarse, Level &fine);
  void cycle(std::size_t level);
  void factor_coarsest();
  void solve_coarsest();

  MPI_Comm comm_;
  std::array<bool, 3> periodic_{};
  bool singular_ = true;
  int sweeps_ = 1;
  std::vector<Level> levels_;
  // coarsest level: every rank's owned cells in gather order, and the dense Cholesky factor
  // (row-major lower triangle) of its matrix
  GatherPlan coarsest_gather_;
  std::vector<double> coarsest_mine_, gathered_, solution_, cholesky_;
  Field operand_;  // multiply()'s input with its halo, in the finest level's layout
};

}  // namespace bubbly::flow
