/* -*- c++ -*- ----------------------------------------------------------
   bubbly: pair style dsmc/bubble -- owns the searching scopes of the DSMC collision algorithm
   (seed §3.3, Algorithm 3.1 lines 19-23: they are rebuilt only when LAMMPS reneighbours, i.e.
   once a bubble has moved more than half the Verlet shell, the neighbor skin) and the per
   type-pair collision parameters. It computes no forces.
------------------------------------------------------------------------- */
#ifdef PAIR_CLASS
// clang-format off
PairStyle(dsmc/bubble,PairDSMCBubble);
// clang-format on
#else

#ifndef LMP_PAIR_DSMC_BUBBLE_H
#define LMP_PAIR_DSMC_BUBBLE_H

#include <cstdint>
#include <vector>

#include "pair.h"

namespace LAMMPS_NS {

class PairDSMCBubble : public Pair {
 public:
  PairDSMCBubble(class LAMMPS *);
  ~PairDSMCBubble() override;
  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;

  double scope() const { return cut_global; }  // searching-scope radius R_s, m
  double restitution(int i, int j) const { return e_[i][j]; }

  // Bins the local and ghost atoms of a group (counting sort on cells of at least R / 3) for
  // scope_of(); call after every reneighbouring, while the atom indices stay valid. R is the
  // radius of the lists scope_of() returns: Rs by default, Rs + skin for a Verlet list whose
  // partners stay complete within Rs until the next reneighbouring (fix dsmc/bubble's seed
  // model); at most Rs + skin, the ghost cut-off.
  void bin_atoms(int groupbit, double radius = -1);
  // The partners of local atom i within R (not i itself, nor its periodic images), as keys
  // id << 32 | inner << 31 | index sorted ascending, i.e. in id order, whatever the rank
  // layout; inner (kInner) marks a partner also within `inner_radius` (< 0: none is marked),
  // from the same distance, so that the caller need not measure it again.
  static constexpr uint64_t kInner = uint64_t(1) << 31;
  static int index_of(uint64_t key) { return int(uint32_t(key) & uint32_t(kInner - 1)); }
  void scope_of(int i, std::vector<uint64_t> &keys, double inner_radius = -1) const;
  // the local and ghost atoms binned, in bin order: visiting the scopes in this order keeps
  // the cells they read in cache
  int binned_count() const { return int(binned_.size()); }
  int binned_index(int k) const { return int(uint32_t(binned_[std::size_t(k)].key)); }

 private:
  void allocate();
  double cut_global = 0;
  double radius_ = 0;  // of the lists of the last bin_atoms()
  double **e_ = nullptr;

  // the bins of bin_atoms(): x fastest, so that the cells of one row are one range of atoms
  double bin_lo_[3] = {0, 0, 0}, bin_size_[3] = {1, 1, 1};
  int nbins_[3] = {1, 1, 1}, reach_[3] = {1, 1, 1};
  // cells of at least R / 3: 3 cells to R, 4 where the rounding of R / 3 makes it 3 + 1 ulp
  static constexpr int kMaxReach = 4;
  static constexpr int kMaxRows = (2 * kMaxReach + 1) * (2 * kMaxReach + 1);
  std::vector<int> bin_start_;  // first binned atom of each cell, and the total at the end
  mutable std::vector<uint64_t> sort_scratch_;  // scope_of's key sort
  mutable unsigned sort_bunched_ = 0;            // and its hint (dsmc/sort_keys.h)
  struct BinnedAtom {
    double x[3];
    uint64_t key;  // id << 32 | local or ghost index
  };
  std::vector<BinnedAtom> binned_;  // in bin order
  std::vector<int> atom_bin_;       // scratch: the cell of each atom (-1: not in the group)
  struct StencilRow {
    int dy, dz, reach_x;  // a row of cells dy, dz away, and how far along x it is in reach
  };
  std::vector<StencilRow> stencil_rows_;
};

}  // namespace LAMMPS_NS

#endif
#endif
