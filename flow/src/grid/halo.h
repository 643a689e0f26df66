// Halo exchange between the Algorithm A.1 boxes (seed §4.2): every halo cell of a rank gets the
// value of the rank that owns it, through periodic images where the domain is periodic.
// Halo cells beyond a non-periodic boundary are left to the boundary conditions (except the
// layer an outlet face lives in, see carry_high).
#pragma once

#include <mpi.h>

#include <array>
#include <vector>

#include "grid/field.h"

namespace bubbly::flow {

class HaloExchange {
 public:
  // `carry_high`: on these (non-periodic) axes the first layer beyond the high boundary travels
  // with the rank that owns the cells next to it, as if it owned it: the normal face of an
  // outlet there is that rank's unknown, stored in its first ghost layer.
  HaloExchange(MPI_Comm comm, const std::vector<IndexBox> &boxes, const std::array<int, 3> &cells,
               const std::array<bool, 3> &periodic, int halo,
               const std::array<bool, 3> &carry_high = {false, false, false});
  // Fills the halos of all given fields (one message per neighbour for all of them).
  // `skip_flat_images`: leave out the images of this rank's own cells along periodic axes one
  // cell thick (a 2D case's z), for a caller that reads the cell itself there instead (the
  // multigrid: those images are copies of whole planes, most of a 2D step's halo traffic).
  void exchange(const std::vector<Field *> &fields, bool skip_flat_images = false);
  const Padded &layout() const { return layout_; }
  int neighbours() const { return int(links_.size()); }

 private:
  struct Region {
    IndexBox cells;            // in the sender's domain indices
    std::array<int, 3> shift;  // receiver index = sender index + shift
  };
  struct Link {
    int rank = 0;
    std::vector<Region> send, recv;  // same order on both ends
    std::vector<double> send_buf, recv_buf;
  };
  static std::vector<Region> regions_needed(const Padded &receiver, const IndexBox &owner_box,
                                            const std::array<int, 3> &cells,
                                            const std::array<bool, 3> &periodic);

  MPI_Comm comm_;
  int rank_ = 0;
  Padded layout_;
  std::vector<Link> links_;
  std::vector<Region> self_;  // periodic images of this rank's own cells
  std::vector<bool> self_flat_;  // self_[n] shifted only along periodic axes one cell thick
};

}  // namespace bubbly::flow
