#include "bubbly/coupler/coupler.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <thread>

namespace bubbly::coupler {
namespace {

constexpr int kTagIntercomm = 24601;
constexpr int kTagHandshake = 1;
constexpr int kTagMeet = 2;
constexpr int kTagFields = 3;
constexpr int kTagDeposits = 4;
constexpr int kMaxHandshakeBytes = 1 << 16;
// the particles' entry in the peer search of a program that ends without coupling (decline)
constexpr int kDeclined = -1;

const char *side_name(Side s) {
  return s == Side::flow ? "bubbly-flow" : "LAMMPS";
}

}  // namespace

bool Coupler::peer_exists(MPI_Comm local) {
  int world = 0, mine = 0;
  MPI_Comm_size(MPI_COMM_WORLD, &world);
  MPI_Comm_size(local, &mine);
  return world > mine;
}

double Coupler::step_limit() const {
  if (!adaptive_ || answers_ == 0) return watchdog_;
  return std::min(watchdog_, std::max(kAnswerFloor, kAnswerFactor * slowest_answer_));
}

void Coupler::wait_all(std::vector<MPI_Request> &requests, const char *what, bool answer) {
  if (requests.empty()) return;
  // Poll rather than block: a peer that died or hangs must not hang us (DESIGN.md "never
  // hang"), and sleeping between polls leaves the core to the other program when the two
  // oversubscribe the machine.
  const auto start = std::chrono::steady_clock::now();
  const double limit = answer ? step_limit() : watchdog_;
  // the sleep doubles from 10 us to 1 ms: a short wait is answered at once, and a long one (the
  // other program's whole step) wakes this process about once a millisecond. Waking every few
  // microseconds cost the other program's ranks a share of the cores they share with us: on
  // the T1 column at 2:2 the flow's step took 15% longer (bench/column.sh).
  long sleep_us = 10;
  int done = 0;
  for (long polls = 0;; ++polls) {
    MPI_Testall(int(requests.size()), requests.data(), &done, MPI_STATUSES_IGNORE);
    if (done) break;
    if (polls > 200) {
      const double waited =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      if (waited > limit) {
        std::ostringstream m;
        m << side_name(side_) << " rank " << rank_ << ": no answer from "
          << side_name(side_ == Side::flow ? Side::particles : Side::flow) << " for " << limit
          << " s while waiting for " << what;
        if (step_ >= 0) m << " (flow step " << step_ << ")";
        if (answer && adaptive_ && answers_ > 0)
          m << "; its " << answers_ << " answers so far took at most " << slowest_answer_
            << " s, and the watchdog allows " << kAnswerFactor << " x that, at least "
            << kAnswerFloor << " s, at most " << watchdog_
            << " s. The other program is stopped, hung or lost; if its steps are only slow, "
               "state a fixed watchdog ([coupling] watchdog, fix bubble/couple watchdog)";
        else
          m << " (the other program stopped or is stuck; raise the watchdog if it is only slow)";
        throw Error(m.str());
      }
      std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
      sleep_us = std::min(2 * sleep_us, 1000L);
    }
  }
  if (answer) {
    slowest_answer_ = std::max(
        slowest_answer_,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    ++answers_;
  }
  requests.clear();
}

void Coupler::decline(double wait_seconds) {
  int mine[2] = {INT_MAX, kDeclined};  // the flow's constructor reads it
  int leaders[2] = {INT_MAX, INT_MAX};
  MPI_Request req = MPI_REQUEST_NULL;
  MPI_Iallreduce(mine, leaders, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &req);
  const auto start = std::chrono::steady_clock::now();
  for (int done = 0; !done;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (done) break;
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        wait_seconds)
      return;  // the other program is gone or stuck: nothing more to tell it
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

Coupler::Coupler(MPI_Comm local, Side side, double watchdog_seconds, bool adaptive)
    : local_(local), side_(side), watchdog_(watchdog_seconds), adaptive_(adaptive) {
  MPI_Comm_rank(local_, &rank_);
  MPI_Comm_size(local_, &size_);
  int world_rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
  int mine[2] = {side == Side::flow ? world_rank : INT_MAX,
                 side == Side::particles ? world_rank : INT_MAX};
  int leaders[2] = {INT_MAX, INT_MAX};
  std::vector<MPI_Request> req(1);
  MPI_Iallreduce(mine, leaders, 2, MPI_INT, MPI_MIN, MPI_COMM_WORLD, &req[0]);
  wait_all(req, "the other program to start coupling (is fix bubble/couple in the LAMMPS input?)");
  const int remote_leader = leaders[side == Side::flow ? 1 : 0];
  if (remote_leader == kDeclined)
    throw Error("LAMMPS ended its input without coupling: it has no fix bubble/couple, or no "
                "run after it (add 'fix ID all bubble/couple substeps N' and a run)");
  if (remote_leader == INT_MAX)
    throw Error(std::string(side_name(side)) +
                ": no process of the other program joined the coupling; launch as "
                "mpirun -np A bubbly-flow case.toml : -np B lmp -m 1 -in in.bubbles");
  MPI_Intercomm_create(local_, 0, MPI_COMM_WORLD, remote_leader, kTagIntercomm, &inter_);
  MPI_Comm_remote_size(inter_, &remote_size_);
}

Coupler::~Coupler() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized && inter_ != MPI_COMM_NULL) MPI_Comm_free(&inter_);
}

Handshake Coupler::handshake(const Handshake &mine) {
  std::string peer_text, message;
  if (rank_ == 0) {
    const std::string text = mine.to_text();
    std::vector<char> buf(kMaxHandshakeBytes);
    std::vector<MPI_Request> req(2);
    MPI_Irecv(buf.data(), kMaxHandshakeBytes, MPI_CHAR, 0, kTagHandshake, inter_, &req[0]);
    MPI_Isend(text.data(), int(text.size()), MPI_CHAR, 0, kTagHandshake, inter_, &req[1]);
    MPI_Status st[2];
    // completion statuses are needed for the count, so poll by hand here
    const auto start = std::chrono::steady_clock::now();
    int done = 0;
    while (true) {
      MPI_Testall(2, req.data(), &done, st);
      if (done) break;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
          watchdog_)
        throw Error(std::string(side_name(side_)) +
                    ": no handshake from the other program within " + std::to_string(watchdog_) +
                    " s");
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    int count = 0;
    MPI_Get_count(&st[0], MPI_CHAR, &count);
    peer_text.assign(buf.data(), std::size_t(count));
    const Handshake peer = Handshake::from_text(peer_text);
    message = side_ == Side::flow ? compare_handshakes(mine, peer) : compare_handshakes(peer, mine);
  }
  auto bcast_string = [&](std::string &s) {
    int n = int(s.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, local_);
    s.resize(std::size_t(n));
    if (n > 0) MPI_Bcast(s.data(), n, MPI_CHAR, 0, local_);
  };
  bcast_string(peer_text);
  bcast_string(message);
  const Handshake peer = Handshake::from_text(peer_text);
  if (!message.empty()) {
    if (rank_ == 0) {
      std::fprintf(stderr, "%s: %s", side_name(side_), message.c_str());
      std::fflush(stderr);
      // meet once more so that both programs have printed before either ends the job
      int token = 1, got = 0;
      std::vector<MPI_Request> req(2);
      MPI_Irecv(&got, 1, MPI_INT, 0, kTagMeet, inter_, &req[0]);
      MPI_Isend(&token, 1, MPI_INT, 0, kTagMeet, inter_, &req[1]);
      try {
        wait_all(req, "the other program to report the handshake mismatch");
      } catch (const Error &) {
      }
    }
    throw HandshakeError(message);
  }
  const Handshake &flow = side_ == Side::flow ? mine : peer;
  grid_.cells = flow.cells;
  grid_.periodic = flow.periodic;
  components_out_ = total_components(flow.fields_out);
  components_in_ = total_components(flow.fields_in);
  return peer;
}

void Coupler::rebuild_map(const IndexBox &my_box) {
  my_box_ = my_box;
  int mine[6] = {my_box.lo[0], my_box.lo[1], my_box.lo[2],
                 my_box.hi[0], my_box.hi[1], my_box.hi[2]};
  std::vector<int> remote(std::size_t(6 * remote_size_)), local(std::size_t(6 * size_));
  std::vector<MPI_Request> req(2);
  // nonblocking on both sides: blocking and nonblocking collectives do not match each other
  MPI_Iallgather(mine, 6, MPI_INT, remote.data(), 6, MPI_INT, inter_, &req[0]);
  MPI_Iallgather(mine, 6, MPI_INT, local.data(), 6, MPI_INT, local_, &req[1]);
  wait_all(req, "the other program's decomposition");
  auto unpack = [](const std::vector<int> &v, int n) {
    std::vector<IndexBox> boxes(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) {
      const int *b = &v[std::size_t(6 * r)];
      boxes[std::size_t(r)].lo = {b[0], b[1], b[2]};
      boxes[std::size_t(r)].hi = {b[3], b[4], b[5]};
    }
    return boxes;
  };
  peer_boxes_ = unpack(remote, remote_size_);
  my_boxes_ = unpack(local, size_);
  // A particles-side box may reach past the grid on a periodic axis: its cells there are images
  // of the grid's. Shifting by whole periods s brings each image onto the flow's boxes; the
  // pieces of a pair come in the order of s on both sides (z, then y, then x, ascending).
  std::array<int, 3> first{0, 0, 0}, last{0, 0, 0};
  const bool particles = side_ == Side::particles;
  for (const IndexBox &b : particles ? std::vector<IndexBox>{my_box} : peer_boxes_) {
    if (b.empty()) continue;
    for (int d = 0; d < 3; ++d) {
      if (!grid_.periodic[std::size_t(d)]) continue;
      const int n = grid_.cells[d];
      auto period = [n](int i) { return i >= 0 ? i / n : -((-i + n - 1) / n); };  // floor(i / n)
      first[d] = std::min(first[d], period(b.lo[d]));
      last[d] = std::max(last[d], period(b.hi[d] - 1));
    }
  }
  std::map<int, Partner> by_rank;
  for (int sz = first[2]; sz <= last[2]; ++sz)
    for (int sy = first[1]; sy <= last[1]; ++sy)
      for (int sx = first[0]; sx <= last[0]; ++sx) {
        const std::array<int, 3> shift{sx * grid_.cells[0], sy * grid_.cells[1],
                                       sz * grid_.cells[2]};
        auto moved = [&shift](IndexBox b, int sign) {
          for (int d = 0; d < 3; ++d) b.lo[d] += sign * shift[d], b.hi[d] += sign * shift[d];
          return b;
        };
        if (particles) {  // my cells at this image, in my (unwrapped) index space
          for (const auto &o : find_overlaps({moved(my_box, -1)}, peer_boxes_))
            by_rank[o.b].pieces.push_back(moved(o.cells, +1));
        } else {  // the grid's cells that the peers' image boxes hold
          std::vector<IndexBox> images;
          for (const auto &b : peer_boxes_) images.push_back(moved(b, -1));
          for (const auto &o : find_overlaps({my_box}, images)) by_rank[o.b].pieces.push_back(o.cells);
        }
      }
  partners_.clear();
  for (auto &[rank, p] : by_rank) {
    p.rank = rank;
    partners_.push_back(std::move(p));
  }
  stats_.rebuilds++;
}

void Coupler::post_header_only(std::int64_t step, Kind kind, int tag) {
  std::vector<MPI_Request> req;
  for (auto &p : partners_) {
    p.send.resize(sizeof(Header));
    const Header h{step, kind};
    std::memcpy(p.send.data(), &h, sizeof h);
    req.emplace_back();
    MPI_Isend(p.send.data(), int(p.send.size()), MPI_BYTE, p.rank, tag, inter_, &req.back());
  }
  wait_all(req, "a control message to be delivered");
}

template <class T>
void Coupler::send_cells(std::int64_t step, const CellStore<T> &store, int tag, const char *what) {
  std::vector<MPI_Request> req;
  const int nc = store.components;
  for (auto &p : partners_) {
    const std::size_t n = std::size_t(p.cells());
    p.send.resize(sizeof(Header) + n * nc * sizeof(T));
    const Header h{step, kData};
    std::memcpy(p.send.data(), &h, sizeof h);
    char *out = p.send.data() + sizeof(Header);
    for (int c = 0; c < nc; ++c)
      for (const IndexBox &piece : p.pieces) {
        const std::size_t row = std::size_t(piece.extent(0)) * sizeof(T);
        for_each_row(piece, [&](int j, int k) {
          std::memcpy(out, store.ptr(c, piece.lo[0], j, k), row);
          out += row;
        });
      }
    req.emplace_back();
    MPI_Isend(p.send.data(), int(p.send.size()), MPI_BYTE, p.rank, tag, inter_, &req.back());
    stats_.bytes_sent += std::int64_t(p.send.size());
  }
  // The sends complete once the other side has posted its receives; waiting here keeps the
  // buffers simple and costs nothing, since the sender next waits for the other side anyway.
  step_ = step;
  wait_all(req, what, true);
}

void Coupler::send_fields(std::int64_t step, const CellArray &fields) {
  if (fields.components != components_out_)
    throw Error("send_fields: component count differs from the handshake");
  send_cells(step, fields, kTagFields, "fields to be taken by the particles side");
}

Coupler::Kind Coupler::receive_from_partners(std::int64_t step, int tag,
                                             std::size_t payload_bytes_per_cell, int components,
                                             const char *what) {
  std::vector<MPI_Request> req;
  for (auto &p : partners_) {
    p.recv.resize(sizeof(Header) +
                  std::size_t(p.cells()) * components * payload_bytes_per_cell);
    req.emplace_back();
    MPI_Irecv(p.recv.data(), int(p.recv.size()), MPI_BYTE, p.rank, tag, inter_, &req.back());
  }
  step_ = step;
  wait_all(req, what, true);
  Kind kind = kData;
  bool first = true;
  for (auto &p : partners_) {
    Header h{};
    std::memcpy(&h, p.recv.data(), sizeof h);
    if (first) kind = Kind(h.kind);
    first = false;
    if (h.kind != kind)
      throw Error("coupling protocol error: partners disagree on the message kind");
    if (h.kind == kData && h.step != step) {
      std::ostringstream m;
      m << side_name(side_) << ": received " << what << " of step " << h.step << " from rank "
        << p.rank << " while expecting step " << step
        << " (the two programs disagree on the step count)";
      throw Error(m.str());
    }
  }
  return kind;
}

Event Coupler::receive_deposits(std::int64_t step, FixedArray &sum) {
  const Kind kind = receive_from_partners(step, kTagDeposits, sizeof(Fixed), components_in_,
                                          "deposits from the particles side");
  if (kind == kRebuild) return Event::rebuild;
  if (kind == kStop) return Event::stop;
  for (auto &p : partners_) {
    const char *in = p.recv.data() + sizeof(Header);
    for (int c = 0; c < components_in_; ++c)
      for (const IndexBox &piece : p.pieces) {
        const int n = piece.extent(0);
        for_each_row(piece, [&](int j, int k) {
          Fixed *dst = &sum.at(c, piece.lo[0], j, k);
          for (int i = 0; i < n; ++i) {
            Fixed v;
            std::memcpy(&v, in, sizeof v);
            in += sizeof v;
            dst[i] += v;
          }
        });
      }
    stats_.bytes_received += std::int64_t(p.recv.size());
  }
  stats_.exchanges++;
  return Event::data;
}

Event Coupler::receive_fields(std::int64_t step, CellArray &fields) {
  const Kind kind = receive_from_partners(step, kTagFields, sizeof(double), components_out_,
                                          "fields from the flow side");
  if (kind == kStop) return Event::stop;
  if (kind != kData) throw Error("coupling protocol error: unexpected control message with fields");
  for (auto &p : partners_) {
    const char *in = p.recv.data() + sizeof(Header);
    for (int c = 0; c < components_out_; ++c)
      for (const IndexBox &piece : p.pieces) {
        const std::size_t row = std::size_t(piece.extent(0)) * sizeof(double);
        for_each_row(piece, [&](int j, int k) {
          std::memcpy(&fields.at(c, piece.lo[0], j, k), in, row);
          in += row;
        });
      }
    stats_.bytes_received += std::int64_t(p.recv.size());
  }
  return Event::data;
}

void Coupler::send_deposits(std::int64_t step, const FixedArray &deposits) {
  if (deposits.components != components_in_)
    throw Error("send_deposits: component count differs from the handshake");
  send_cells(step, deposits, kTagDeposits, "deposits to be taken by the flow side");
  stats_.exchanges++;
}

void Coupler::notify_rebuild(std::int64_t step) {
  post_header_only(step, kRebuild, kTagDeposits);
}

void Coupler::send_stop(std::int64_t step) {
  post_header_only(step, kStop, side_ == Side::flow ? kTagFields : kTagDeposits);
}

}  // namespace bubbly::coupler
