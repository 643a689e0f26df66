/* -*- c++ -*- ----------------------------------------------------------
   bubbly: fix dsmc/bubble -- stochastic hard-sphere collisions of bubbles by DSMC
   (seed §3.3, Algorithm 3.1): every bubble draws one partner from its searching scope and
   collides with probability P_ij (kinetics.h), with Ma-Ahmadi's g0 from the scope's fraction;
   by default as Algorithm 3.1 writes it (approach test on the positions, impulse along the
   line of centres, positions updated within the step, nearest-neighbour collisions for
   St < 1). A bubble takes part in at most one collision per pass (conflicts resolved by
   priority across ranks), so that pairs straddling a sub-domain boundary conserve momentum,
   and for e = 1 energy, to round-off.
------------------------------------------------------------------------- */
#ifdef FIX_CLASS
// clang-format off
FixStyle(dsmc/bubble,FixDSMCBubble);
// clang-format on
#else

#ifndef LMP_FIX_DSMC_BUBBLE_H
#define LMP_FIX_DSMC_BUBBLE_H

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "dsmc/huge_pages.h"
#include "fix.h"
#include "phase_timer.h"

namespace LAMMPS_NS {

class FixDSMCBubble : public Fix {
 public:
  FixDSMCBubble(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void init_list(int, class NeighList *) override {}
  void end_of_step() override;
  double compute_vector(int) override;
  int pack_forward_comm(int, int *, double *, int, int *) override;
  void unpack_forward_comm(int, int, double *) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  void post_run() override;
  void write_restart(FILE *) override;
  void restart(char *) override;

 private:
  struct Proposal {
    int i, j;      // local indices; j may be a ghost
    double prio;   // the larger wins when proposals share a bubble
    double n[3];   // collision normal
    bool nearest;  // a nearest-neighbour collision (Algorithm 3.1 lines 13-14)
  };
  // what the forward/reverse communications of this fix carry
  enum class Exchange { priority, impulse, velocity, owner };
  // collision MODEL: seed (Algorithm 3.1 lines 10-12: approach test on the positions, impulse
  // along the line of centres, acceptance 2 P_ij), impact (no positions: a normal drawn from
  // the hard-sphere impact distribution). doc/fix_dsmc_bubble.md derives the factor 2
  enum class Model { seed, impact };
  Model model_ = Model::seed;
  bool uses_positions() const { return model_ != Model::impact; }
  // the largest factor of the acceptance over N_s/V_s (pi d_ij^2 / 2) |g| g_ij dt
  double acceptance_factor() const;
  // the time left in the step after round k of R, over which a collision of that round moves
  // the pair with its new velocities (Algorithm 3.1 line 18)
  double time_left(int round, int rounds) const;
  unsigned seed_ = 0;
  double local_step_ = 1.0 / 3.0;  // Delta t_p,i = local_step / f_i (Algorithm 3.1 line 6)
  int max_substeps_ = 1000;
  class PairDSMCBubble *pair_ = nullptr;
  double collisions_ = 0;        // this rank, since the fix was defined
  double remote_partners_ = 0;   // collisions whose partner is a ghost
  double max_probability2_ = 0;  // square of the largest P_ij of one sub-step
  double max_substeps_met_ = 0;
  double deferred_ = 0;            // proposals that lost a conflict and were tried again
  double dropped_ = 0;             // deferred proposals no longer approaching when their turn came
  double nearest_collisions_ = 0;  // of collisions_, nearest-neighbour ones

  // nearest_neighbour auto|off|TAU_L MU_L: for bubbles of Stokes number St < 1, a rejected
  // random partner is replaced by the nearest one of the scope if they overlap and approach
  // (Algorithm 3.1 lines 13-14). auto (default): St of fix bubble/forces (its liquid and
  // closures), off without one; TAU_L MU_L (dry runs): St = rho d^2 / (18 MU_L TAU_L)
  enum class Nearest { automatic, off, given };
  Nearest nearest_mode_ = Nearest::automatic;
  double tau_liquid_ = 0, mu_liquid_ = 0;  // given
  class FixBubbleForces *forces_ = nullptr;
  std::vector<std::array<double, 3>> stokes_cache_;  // (d, rho, St) met so far (few sizes)
  bool nearest_on() const;
  double stokes_number(double d, double rho);
  std::vector<int> nearest_;  // per scope: the nearest partner (index in scope_partners_) if
                              // the bubble's St < 1 and they overlap, else -1; this step
  void find_nearest();
  // boundary_nearest yes: the same nearest-neighbour rule, whatever the Stokes number, for
  // bubbles within Rs of a process boundary (the seed's §4.4.2); it makes the outcome depend
  // on the rank layout
  bool boundary_nearest_ = false;
  bool near_process_boundary(const double *xi) const;

  // the searching scope of every local bubble of the group, in id order (CSR), fixed over a step
  // (what a step reads, kept small: the scopes are swept three times per step)
  struct Scope {
    int i;                     // local index
    int begin, end;            // range in scope_partners_
    int substeps;              // n_i = ceil(f_i dt / local_step)
    int inside;                // partners within Rs at the rebuild (of the Verlet list for seed)
    int near_begin, near_end;  // range in near_: the partners that may touch before the rebuild
    double weight;             // sum of the weights pi d_ij^2 g_ij / V_s of the partners within Rs
    double weight_max;         // the largest of them
    double dt_sub;             // dt / n_i
    // where the partners' weights start in scope_weights_, or -1 when all partners have one
    // weight (bubbles of one size), which is then weight_max: a monodisperse scope stores none
    int weights;
    // a bound of |v_i - v_j| over the partners at count_substeps: the first round's acceptance
    // bound in propose (|v_i| + max |v| or less)
    double relative;
    template <class Weights>
    double weight_of(const Weights &w, int k) const {
      return weights < 0 ? weight_max : w[std::size_t(weights + k - begin)];
    }
  };
  template <class T>
  using Big = std::vector<T, bubbly::dsmc::HugePageAllocator<T>>;
  Big<Scope> scopes_, sorted_scopes_;  // (the second: scratch of build_scopes)
  std::vector<int> scope_order_;       // scratch of build_scopes
  bigint scopes_step_ = -1;  // last step the scopes were used (-1: never built)
  // the scopes of more than one sub-step this step, in order: the only ones that propose in a
  // round before the last (a scope of one sub-step proposes in the last round alone)
  std::vector<int> busy_;
  std::vector<int> next_round_;  // per round: the first one from it on where this rank proposes
  Big<int> scope_partners_;
  // per scope, the partners (indices into scope_partners_) closer than r_i + r_max + skin at the
  // rebuild: the only ones that can overlap i before the next one (each bubble moves less than
  // half the skin), so the nearest-neighbour search reads these instead of the whole scope
  Big<int> near_;
  Big<double> scope_weights_;  // pi d_ij^2 g_ij / V_s of each partner (Scope::weights)
  std::vector<uint64_t> candidates_;   // id << 32 | local index, in id order
  void build_scopes();
  int count_substeps();  // returns the largest n_i of this rank
  double fastest_speed();  // a sweep of every local and ghost bubble
  double fastest_ = 0;      // the largest bubble speed at the start of the round
  // Between rounds the largest |v|^2 follows the collisions instead of a sweep per round (one
  // fast bubble can set hundreds of rounds): every changed velocity raises it to the new value;
  // a change of a bubble that may have been the fastest (its old |v|^2 equal to the largest)
  // marks it stale, and the next round sweeps again. Either way the exact maximum
  double fastest2_ = 0;
  bool fastest_stale_ = true;
  static double speed2(const double *v) { return v[0] * v[0] + v[1] * v[1] + v[2] * v[2]; }
  void velocity_changed(double old2, const double *v) {
    if (old2 >= fastest2_) fastest_stale_ = true;
    fastest2_ = std::max(fastest2_, speed2(v));
  }
  void take_velocity(double *vq, const double *in);
  double scope_volume(const double *xi, double radius) const;
  void propose(int round, int rounds);
  void resolve(int round, int rounds);
  double shift_ = 0;  // time_left of the round being resolved (positions move by dv * shift_)

  std::vector<Proposal> proposals_, pending_;
  std::vector<double> pair_collisions_;  // this rank, per type pair I <= J
  int pair_index(int a, int b) const;
  std::vector<double> best_;     // highest priority of a proposal touching each bubble
  std::vector<double> impulse_;  // velocity change of ghost partners, 3 per atom
  // what the exchanges of a pass wrote into best_ and impulse_ (the atoms of the messages), and
  // the ghosts given an impulse here: a pass resets and applies those, not every atom
  std::vector<int> best_written_, impulse_written_, ghost_kicked_, applied_;
  // Adding a zero impulse turns a -0.0 of a velocity (a position, with shift_) into +0.0; the
  // sweep over every local bubble that once applied the impulses did so for all of them at each
  // pass. Nothing in a step makes a -0.0 again once they are +0.0 (a sum is -0.0 only if both
  // terms are), so the first such pass of a step sweeps every bubble and the others only
  // those the exchange touched: the same bits
  bool signs_swept_ = false, positions_swept_ = false;
  Exchange exchange_ = Exchange::priority;
  // The exchanges of resolve carry only what a pass changed (a pass changes a few bubbles of
  // the many ghosts): a count, then the index in the swap's list and the values of each, or
  // every atom of the list when that is shorter (the count -1). moved_ marks the local and ghost
  // atoms whose velocity (and position) changed since the last velocity exchange, ghosts too
  // so that a ghost of a ghost hears of it in a later swap; the ghosts of everything else hold
  // their owners' bits already
  std::vector<unsigned char> moved_;
  std::vector<int> moved_list_;
  void mark_moved(int q) {
    if (moved_[std::size_t(q)]) return;
    moved_[std::size_t(q)] = 1;
    moved_list_.push_back(q);
  }
  void forward_velocities(int size);  // the velocity exchange; clears moved_
  // a fix that may change velocities after LAMMPS's forward communication of the step
  // (post_force, final_integrate, or an end_of_step before this fix) leaves the ghosts behind
  // their owners: then a step starts with an exchange of every velocity (set at init)
  bool sync_ghosts_ = false;
  bool send_all_ = false;  // the velocity exchange sends every atom of its lists
  // the step, its collectives, its scope rebuilds
  bubbly::PhaseTimer timer_, comm_timer_, scope_timer_;

  // boundary_momentum yes: the momentum this rank's bubbles received in collisions with the
  // bubbles of each rank b (3 per rank), and how many (seed eq. 12, Table 4)
  bool boundary_momentum_ = false;
  std::vector<double> owner_;                  // owning rank of every local and ghost bubble
  std::vector<double> boundary_momentum_sum_;  // 3 per rank
  std::vector<double> boundary_collisions_;    // 1 per rank
  void find_owners();
  void report_boundary_momentum();
};

}  // namespace LAMMPS_NS

#endif
#endif
