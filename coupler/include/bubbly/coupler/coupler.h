// The MPI end of the coupling, one object per program: peer discovery on MPI_COMM_WORLD, the
// intercommunicator, the start-up handshake, the overlap map between the two decompositions,
// and the per-step exchange (nonblocking point-to-point between overlapping pairs only).
//
// Protocol of one flow step k (seed Algorithm 4.1, DESIGN.md "One flow time step"):
//   flow:      send_fields(k)   -> receive_deposits(k)
//   particles: receive_fields(k) ... N_i bubble steps ... send_deposits(k)
// A particles-side layout change (LAMMPS `balance`, `fix balance`) is announced in place of the
// deposits (notify_rebuild); both sides then call rebuild_map() and the flow re-sends fields(k).
// The flow ends with send_stop(); the particles side ends early with send_stop() too.
#pragma once

#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "bubbly/coupler/box.h"
#include "bubbly/coupler/fixed_sum.h"
#include "bubbly/coupler/grid.h"
#include "bubbly/coupler/handshake.h"
#include "bubbly/coupler/overlap.h"

namespace bubbly::coupler {

enum class Side { flow = 0, particles = 1 };

// Anything that must end the coupled job; the message is for the user.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
// A handshake mismatch; its message was printed by the leader before it was thrown.
class HandshakeError : public Error {
 public:
  using Error::Error;
};

// Values over a box of cells, component-major: at(c, i, j, k), rows along i contiguous.
template <class T>
struct CellStore {
  IndexBox box;
  int components = 0;
  std::vector<T> data;
  void resize(const IndexBox &b, int ncomp) {
    box = b;
    components = ncomp;
    data.assign(static_cast<std::size_t>(b.cells()) * ncomp, T(0));
  }
  void zero() { std::fill(data.begin(), data.end(), T(0)); }
  std::size_t index(int c, int i, int j, int k) const {
    return std::size_t(c * box.cells() + box.offset(i, j, k));
  }
  T &at(int c, int i, int j, int k) { return data[index(c, i, j, k)]; }
  T at(int c, int i, int j, int k) const { return data[index(c, i, j, k)]; }
  const T *ptr(int c, int i, int j, int k) const { return &data[index(c, i, j, k)]; }
};
using CellArray = CellStore<double>;  // liquid fields, flow -> particles
using FixedArray = CellStore<Fixed>;  // exact deposit sums (fixed_sum.h), particles -> flow

enum class Event { data, rebuild, stop };

struct ExchangeStats {
  std::int64_t exchanges = 0;
  std::int64_t bytes_sent = 0;
  std::int64_t bytes_received = 0;
  int rebuilds = 0;
};

class Coupler {
 public:
  // True when MPI_COMM_WORLD holds more processes than `local` (another program runs beside).
  static bool peer_exists(MPI_Comm local);

  // Finds the peer program (a reduction on MPI_COMM_WORLD both programs make) and builds the
  // intercommunicator. `local` is this program's communicator after the -mpicolor split.
  // Waits at most `watchdog_seconds` for the peer at every blocking point; throws Error then.
  // An adaptive watchdog (the default of both programs) shortens the wait for the step
  // exchanges once some have been made: kAnswerFactor x the slowest answer so far, at least
  // kAnswerFloor s, at most watchdog_seconds. A stopped or hung peer is then found in about a
  // minute on a laptop, while a cluster's slow steps raise the limit by themselves.
  Coupler(MPI_Comm local, Side side, double watchdog_seconds, bool adaptive = false);
  static constexpr double kAnswerFactor = 100.0;
  static constexpr double kAnswerFloor = 60.0;
  // A program that ends without ever coupling (a LAMMPS input without fix bubble/couple, or
  // no run after it) joins the peer search with this word instead, so that the other program
  // stops at once with a message instead of waiting out its watchdog. Collective over the
  // calling program's processes; waits at most wait_seconds for the other.
  static void decline(double wait_seconds);
  ~Coupler();
  Coupler(const Coupler &) = delete;
  Coupler &operator=(const Coupler &) = delete;

  // Exchanges handshakes (leader to leader) and compares them. Returns the peer's statement.
  // On a mismatch every rank of both programs throws Error with the same message; the leaders
  // have printed it to stderr before, and the two sides have met once more so that both did.
  Handshake handshake(const Handshake &mine);

  // Collective over both programs: states this rank's box (flow: owned cells; particles: the
  // cells its sub-domain and halo touch) and learns every box of the other side.
  void rebuild_map(const IndexBox &my_box);

  // --- flow side ---
  void send_fields(std::int64_t step, const CellArray &fields);
  // Adds the deposits of every partner into `sum` (over the owned box). Returns rebuild or stop
  // when the particles side said so instead of sending data (then `sum` is untouched).
  Event receive_deposits(std::int64_t step, FixedArray &sum);

  // --- particles side ---
  // Fills `fields` (over this rank's box) from the owning flow ranks; or reports stop.
  Event receive_fields(std::int64_t step, CellArray &fields);
  void send_deposits(std::int64_t step, const FixedArray &deposits);
  void notify_rebuild(std::int64_t step);

  // Either side: tells every current partner that this program is done.
  void send_stop(std::int64_t step);

  const std::vector<IndexBox> &peer_boxes() const { return peer_boxes_; }
  const std::vector<IndexBox> &my_side_boxes() const { return my_boxes_; }
  int partner_count() const { return int(partners_.size()); }
  const ExchangeStats &stats() const { return stats_; }
  int local_rank() const { return rank_; }
  MPI_Comm intercomm() const { return inter_; }
  double watchdog_seconds() const { return watchdog_; }

 private:
  struct Partner {
    int rank = 0;    // rank in the remote group
    // the shared cells in this side's index space, one piece per periodic image (a box of the
    // particles side may reach past the grid on a periodic axis); both sides list the pieces of
    // a pair in the same order, so a message is their cells one piece after another
    std::vector<IndexBox> pieces;
    std::int64_t cells() const {
      std::int64_t n = 0;
      for (const auto &b : pieces) n += b.cells();
      return n;
    }
    std::vector<char> send, recv;
  };
  enum Kind : std::int64_t { kData = 1, kRebuild = 2, kStop = 3 };
  struct Header {
    std::int64_t step;
    std::int64_t kind;
  };

  // `answer`: a step exchange, timed by the adaptive watchdog (and timing it)
  void wait_all(std::vector<MPI_Request> &requests, const char *what, bool answer = false);
  double step_limit() const;
  void post_header_only(std::int64_t step, Kind kind, int tag);
  // Sends each partner its share of `store` (all components over the shared cells).
  template <class T>
  void send_cells(std::int64_t step, const CellStore<T> &store, int tag, const char *what);
  // Receives one message per partner on `tag`; returns the common kind, checks the step.
  Kind receive_from_partners(std::int64_t step, int tag, std::size_t payload_bytes_per_cell,
                             int components, const char *what);

  MPI_Comm local_ = MPI_COMM_NULL;
  MPI_Comm inter_ = MPI_COMM_NULL;
  Side side_;
  double watchdog_;
  bool adaptive_ = false;
  double slowest_answer_ = 0;  // s, the longest step exchange wait so far
  std::int64_t answers_ = 0;
  std::int64_t step_ = -1;  // the flow step of the exchange under way, for messages
  int rank_ = 0, size_ = 1, remote_size_ = 0;
  int components_out_ = 0, components_in_ = 0;
  IndexBox my_box_;
  GridSpec grid_;  // the flow's cells and periodic axes (from the handshake)
  std::vector<IndexBox> my_boxes_, peer_boxes_;
  std::vector<Partner> partners_;
  ExchangeStats stats_;
};

// Analytic cell value used by the coupling self-test: exact in double, distinct for every
// (component, cell, step), computed by the same code on both sides.
inline double selftest_field_value(int component, int i, int j, int k, std::int64_t step) {
  const std::int64_t code = ((std::int64_t(component) * 1024 + i) * 1024 + j) * 1024 + k;
  return double(code) + 0.25 * double(step % 1024);
}
// Per-cell code deposited by every self-test particle (exact dyadic, < 2^10).
inline double selftest_cell_code(int i, int j, int k) {
  return std::ldexp(double((std::int64_t(i) * 1024 + j) * 1024 + k), -20);
}

}  // namespace bubbly::coupler
