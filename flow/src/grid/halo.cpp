#include "grid/halo.h"

#include <algorithm>
#include <stdexcept>

namespace bubbly::flow {

std::vector<HaloExchange::Region> HaloExchange::regions_needed(
    const Padded &receiver, const IndexBox &owner_box, const std::array<int, 3> &cells,
    const std::array<bool, 3> &periodic) {
  std::vector<Region> out;
  // the periodic images of the owner's box the receiver's padded box can reach (a thin axis,
  // e.g. one cell in z, needs several images to fill a deep halo)
  std::array<int, 3> reach{};
  for (int d = 0; d < 3; ++d)
    reach[d] = periodic[d] ? (receiver.halo + cells[d] - 1) / cells[d] : 0;
  for (int sz = -reach[2]; sz <= reach[2]; ++sz)
    for (int sy = -reach[1]; sy <= reach[1]; ++sy)
      for (int sx = -reach[0]; sx <= reach[0]; ++sx) {
        Region r;
        r.shift = {sx * cells[0], sy * cells[1], sz * cells[2]};
        IndexBox image = owner_box;  // the owner's cells as they appear in this image
        for (int d = 0; d < 3; ++d) {
          image.lo[d] += r.shift[d];
          image.hi[d] += r.shift[d];
        }
        const IndexBox need = coupler::intersect(receiver.box, image);
        // an empty overlap, or the receiver's own cells (shift 0 onto itself), needs no copy
        if (need.empty() || coupler::intersect(need, receiver.owned) == need) continue;
        r.cells = need;
        for (int d = 0; d < 3; ++d) {
          r.cells.lo[d] -= r.shift[d];
          r.cells.hi[d] -= r.shift[d];
        }
        out.push_back(r);
      }
  return out;
}

HaloExchange::HaloExchange(MPI_Comm comm, const std::vector<IndexBox> &boxes,
                           const std::array<int, 3> &cells, const std::array<bool, 3> &periodic,
                           int halo, const std::array<bool, 3> &carry_high)
    : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  layout_ = Padded(boxes[std::size_t(rank_)], halo);
  // what each rank sends from: its cells, plus the carried layer beyond a high boundary
  auto source = [&](int q) {
    IndexBox b = boxes[std::size_t(q)];
    if (b.empty()) return b;  // a rank without cells (a coarse multigrid level) carries nothing
    for (int d = 0; d < 3; ++d)
      if (carry_high[std::size_t(d)] && !periodic[std::size_t(d)] && b.hi[d] == cells[d])
        b.hi[d] += 1;
    return b;
  };
  for (int q = 0; q < int(boxes.size()); ++q) {
    const Padded theirs(boxes[std::size_t(q)], halo);
    auto recv = regions_needed(layout_, source(q), cells, periodic);
    if (q == rank_) {
      // its own carried layer needs no copy onto itself
      recv.erase(std::remove_if(recv.begin(), recv.end(),
                                [](const Region &r) {
                                  return r.shift[0] == 0 && r.shift[1] == 0 && r.shift[2] == 0;
                                }),
                 recv.end());
      self_ = recv;
      for (const Region &r : self_) {
        bool flat = true;
        for (int d = 0; d < 3; ++d)
          if (r.shift[std::size_t(d)] != 0 && !(periodic[std::size_t(d)] && cells[std::size_t(d)] == 1))
            flat = false;
        self_flat_.push_back(flat);
      }
      continue;
    }
    auto send = regions_needed(theirs, source(rank_), cells, periodic);
    if (recv.empty() && send.empty()) continue;
    Link l;
    l.rank = q;
    l.recv = std::move(recv);
    l.send = std::move(send);
    links_.push_back(std::move(l));
  }
}

void HaloExchange::exchange(const std::vector<Field *> &fields, bool skip_flat_images) {
  auto count = [](const std::vector<Region> &rs) {
    std::size_t n = 0;
    for (const auto &r : rs) n += std::size_t(r.cells.cells());
    return n;
  };
  // the regions move row by row along x, where a field's cells are consecutive (Padded)
  auto row = [](Field &f, const Region &r, int j, int k, bool shifted) {
    const int s0 = shifted ? r.shift[0] : 0, s1 = shifted ? r.shift[1] : 0,
              s2 = shifted ? r.shift[2] : 0;
    return &f(r.cells.lo[0] + s0, j + s1, k + s2);
  };
  std::vector<MPI_Request> req;
  req.reserve(2 * links_.size());
  for (auto &l : links_) {
    l.recv_buf.resize(count(l.recv) * fields.size());
    req.emplace_back();
    MPI_Irecv(l.recv_buf.data(), int(l.recv_buf.size()), MPI_DOUBLE, l.rank, 7, comm_, &req.back());
  }
  for (auto &l : links_) {
    l.send_buf.resize(count(l.send) * fields.size());
    double *out = l.send_buf.data();
    for (Field *f : fields)
      for (const auto &r : l.send)
        coupler::for_each_row(r.cells, [&](int j, int k) {
          const double *from = row(*f, r, j, k, false);
          out = std::copy(from, from + r.cells.extent(0), out);
        });
    req.emplace_back();
    MPI_Isend(l.send_buf.data(), int(l.send_buf.size()), MPI_DOUBLE, l.rank, 7, comm_, &req.back());
  }
  for (Field *f : fields)
    for (std::size_t n = 0; n < self_.size(); ++n) {
      if (skip_flat_images && self_flat_[n]) continue;
      const Region &r = self_[n];
      coupler::for_each_row(r.cells, [&](int j, int k) {
        const double *from = row(*f, r, j, k, false);
        std::copy(from, from + r.cells.extent(0), row(*f, r, j, k, true));
      });
    }
  MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
  for (auto &l : links_) {
    const double *in = l.recv_buf.data();
    for (Field *f : fields)
      for (const auto &r : l.recv)
        coupler::for_each_row(r.cells, [&](int j, int k) {
          std::copy(in, in + r.cells.extent(0), row(*f, r, j, k, true));
          in += r.cells.extent(0);
        });
  }
}

}  // namespace bubbly::flow
