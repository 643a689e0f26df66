// fix dsmc/bubble: see doc/fix_dsmc_bubble.md. Collision kernel: dsmc/kinetics.h.
#include "fix_dsmc_bubble.h"

#include <Random123/philox.h>

#include <algorithm>
#include <limits>
#include <cmath>
#include <cstring>
#include <string>

#include "atom.h"
#include "comm.h"
#include "domain.h"
#include "dsmc/kinetics.h"
#include "error.h"
#include "fix_bubble_forces.h"
#include "force.h"
#include "keywords.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "pair_dsmc_bubble.h"
#include "update.h"
#include "utils.h"

using namespace LAMMPS_NS;
using namespace FixConst;

FixDSMCBubble::FixDSMCBubble(LAMMPS *lmp_, int narg, char **arg) : Fix(lmp_, narg, arg) {
  const char *usage =
      "fix ID group dsmc/bubble seed S [collision seed|impact] [local_step F] "
      "[max_substeps M] [nearest_neighbour auto|off|TAU_L MU_L] [boundary_nearest yes|no] "
      "[boundary_momentum yes|no] (see particles/doc/fix_dsmc_bubble.md)";
  if (narg < 5 || strcmp(arg[3], "seed") != 0)
    error->all(FLERR, fmt::format("Illegal fix dsmc/bubble command: expected {}", usage));
  const int s = utils::inumeric(FLERR, arg[4], false, lmp);
  if (s <= 0)
    error->all(FLERR, fmt::format("Illegal fix dsmc/bubble seed {}: must be > 0", arg[4]));
  seed_ = unsigned(s);
  bubbly::lammps::Keywords kw(lmp, "fix dsmc/bubble", narg, arg, 5,
                              std::string("valid keywords are collision, local_step, "
                                          "max_substeps, nearest_neighbour, boundary_nearest, "
                                          "boundary_momentum; ") +
                                  usage);
  while (kw.more()) {
    const std::string key = kw.next();
    if (key == "collision") {
      // seed: Algorithm 3.1; impact: the earlier impact model
      model_ = kw.choice({"seed", "impact"}) == "seed" ? Model::seed : Model::impact;
    } else if (key == "local_step") {
      local_step_ = kw.number();
      if (!(local_step_ > 0 && local_step_ <= 1))
        kw.fail(0,
                "must be in (0, 1] (the fraction of a mean free time per sub-step; the seed "
                "uses 1/3)");
    } else if (key == "max_substeps") {
      max_substeps_ = kw.integer(0, 1);
    } else if (key == "nearest_neighbour") {
      const std::string first = kw.value();
      if (first == "auto" || first == "off") {
        nearest_mode_ = first == "auto" ? Nearest::automatic : Nearest::off;
        continue;
      }
      if (!kw.more_values(2) || !utils::is_double(kw.value(0)) || !utils::is_double(kw.value(1)))
        kw.fail(0, std::string("expected auto, off, or the liquid response time TAU_L and "
                               "viscosity MU_L (two numbers); ") +
                       usage);
      tau_liquid_ = kw.number(0);
      mu_liquid_ = kw.number(1);
      if (!(tau_liquid_ > 0) || !(mu_liquid_ > 0))
        error->all(FLERR, fmt::format("Illegal fix dsmc/bubble nearest_neighbour {} {}: the liquid "
                                      "response time and viscosity must be > 0",
                                      kw.value(0), kw.value(1)));
      nearest_mode_ = Nearest::given;
    } else if (key == "boundary_nearest" || key == "boundary_momentum") {
      (key == "boundary_nearest" ? boundary_nearest_ : boundary_momentum_) = kw.yes_no();
    } else {
      kw.unknown();
    }
  }
  nevery = 1;
  // Comm sizes its buffers from these at init
  // velocities, and positions moved within the step (Algorithm 3.1 line 18), and the count that
  // heads a list of changes (moved_)
  comm_forward = 7;
  comm_reverse = 5;  // the impulse and, for boundary_momentum, the rank it comes from; the count
  vector_flag = 1;
  // 6 totals, then the collisions of every type pair I <= J: (1,1), (1,2), ..., (2,2), ...
  const int nt = atom->ntypes;
  size_vector = 6 + nt * (nt + 1) / 2 + 1;  // and last the nearest-neighbour collisions
  pair_collisions_.assign(std::size_t(nt * (nt + 1) / 2), 0.0);
  global_freq = 1;
  extvector = 0;
  restart_global = 1;
  boundary_momentum_sum_.assign(std::size_t(3 * comm->nprocs), 0.0);
  boundary_collisions_.assign(std::size_t(comm->nprocs), 0.0);
}

int FixDSMCBubble::setmask() {
  return END_OF_STEP;
}

void FixDSMCBubble::init() {
  pair_ = dynamic_cast<PairDSMCBubble *>(force->pair_match("dsmc/bubble", 1));
  if (!pair_)
    error->all(FLERR,
               "Fix dsmc/bubble requires pair_style dsmc/bubble (it provides the searching scope)");
  if (!atom->radius_flag || !atom->rmass_flag)
    error->all(FLERR, "Fix dsmc/bubble requires atom_style sphere (radius and rmass)");
  if (uses_positions() && domain->triclinic)
    error->all(FLERR,
               "Fix dsmc/bubble collision seed needs an orthogonal box (it "
               "moves ghost positions within the step); use collision impact");
  // the liquid of Algorithm 3.1 line 13 is fix bubble/forces's (one place for its properties)
  forces_ = nullptr;
  for (int f = 0; f < modify->nfix && !forces_; ++f)
    forces_ = dynamic_cast<FixBubbleForces *>(modify->fix[f]);
  stokes_cache_.clear();
  // the ghosts' velocities are their owners' at end_of_step unless a fix changes them after
  // LAMMPS's communication of the step: any post_force or final_integrate fix (fix nve's
  // second half, a thermostat), or an end_of_step fix before this one that is not known to
  // leave velocities alone
  sync_ghosts_ = modify->n_post_force > 0 || modify->n_final_integrate > 0;
  static const char *const quiet[] = {"bubble/couple", "ave/time",      "ave/atom", "ave/chunk",
                                      "ave/histo",     "ave/correlate", "print",    "store/state",
                                      "vector"};
  for (int f = 0; f < modify->nfix && modify->fix[f] != this; ++f)
    if ((modify->fmask[f] & FixConst::END_OF_STEP) &&
        std::none_of(std::begin(quiet), std::end(quiet),
                     [&](const char *q) { return std::strcmp(q, modify->fix[f]->style) == 0; }))
      sync_ghosts_ = true;
  // without 'comm_modify vel yes' LAMMPS sends the ghosts no velocities: the fix sends them
  // itself at the start of its step (LAMMPS's step then sends 3 values a ghost, not 9)
  if (!comm->ghost_velocity) sync_ghosts_ = true;
  if (uses_positions() && !neighbor->dist_check && comm->me == 0)
    error->warning(FLERR,
                   "Fix dsmc/bubble collision seed keeps a Verlet list of Rs + skin, "
                   "complete only if LAMMPS reneighbours once a bubble has moved half "
                   "the skin: use 'neigh_modify check yes'");
}

void FixDSMCBubble::setup(int) {
  // the seed's model: the scopes of the positions a run starts from, as the neighbour list
  // LAMMPS has just built, so that a run continued from a restart file written on a
  // reneighbouring step draws from the same scopes as the uninterrupted run, which built them
  // at the end of that step (the impact model keeps its earlier rule: at the first step)
  if (!uses_positions()) return;
  build_scopes();
  if (boundary_momentum_) find_owners();
  scopes_step_ = update->ntimestep;
}

bool FixDSMCBubble::nearest_on() const {
  // auto: Algorithm 3.1 lines 13-14 belong to the seed's model; the impact model keeps its
  // earlier default (off) unless the liquid time is given
  return nearest_mode_ == Nearest::given ||
         (nearest_mode_ == Nearest::automatic && forces_ && model_ == Model::seed);
}

double FixDSMCBubble::stokes_number(double d, double rho) {
  // Algorithm 3.1 line 13, St = tau_bub / tau_l: from fix bubble/forces (its liquid and
  // closures), or for a dry run from the given tau_l and mu_l (Stokes drag on the gas alone)
  if (nearest_mode_ == Nearest::given) return rho * d * d / (18.0 * mu_liquid_ * tau_liquid_);
  for (const auto &c : stokes_cache_)
    if (c[0] == d && c[1] == rho) return c[2];
  const double st = forces_->stokes_number(d, rho);
  if (stokes_cache_.size() < 64) stokes_cache_.push_back({d, rho, st});
  return st;
}

double FixDSMCBubble::acceptance_factor() const {
  // seed: only approaching pairs collide, half of those drawn from an isotropic scope, so 2
  return model_ == Model::seed ? 2.0 : 1.0;
}

double FixDSMCBubble::time_left(int round, int rounds) const {
  // round k of R ends at (k + 1) dt / R: a collision there changes where the pair is at the end
  // of the step by dv (R - k - 1) dt / R. The impact model keeps the positions of the step
  if (!uses_positions()) return 0.0;
  return update->dt * double(rounds - round - 1) / double(rounds);
}

namespace {
double u01(uint32_t w) {
  return (double(w) + 0.5) * (1.0 / 4294967296.0);
}
}  // namespace

void FixDSMCBubble::end_of_step() {
  // Algorithm 3.1 with the local time step: bubble i takes n_i = ceil(f_i dt / local_step)
  // sub-steps of dt / n_i (line 6: Delta t_p,i = lambda_i / (3 |v_i|) = 1 / (3 f_i) by default).
  // The sub-steps run as global rounds so that pairs across ranks stay consistent; in each
  // round (1) every bubble due proposes a collision; (2) a bubble in several proposals keeps the
  // one of highest priority (reverse then forward comm of the maximum) and the losers wait for
  // the next pass of the same round, so no accepted collision is lost; (3) the winners collide,
  // the owner of i sending j's impulse to j's owner. In the seed's models a collision of round k
  // of R also moves the pair by dv (R - k - 1) dt / R (line 18: they fly apart for the rest of
  // the step); the impact model keeps the positions of the step.
  // the scopes follow the neighbour list: refreshed when it is rebuilt, i.e. once a bubble has
  // moved more than half the shell (Algorithm 3.1 lines 19-23); the local indices they hold are
  // valid exactly until then
  timer_.start();
  signs_swept_ = positions_swept_ = false;  // (LAMMPS's integration may have made a -0.0)
  if (neighbor->ago == 0 || scopes_step_ < 0) {
    scope_timer_.start();
    build_scopes();
    if (boundary_momentum_) find_owners();
    scope_timer_.stop();
  }
  scopes_step_ = update->ntimestep;
  // the work of the step: the pairs in this rank's scopes (the density the proposals draw on)
  timer_.count(double(scope_partners_.size()));
  if (sync_ghosts_) {
    shift_ = 0;
    send_all_ = true;
    forward_velocities(3);
    send_all_ = false;
  }
  int mine = count_substeps(), rounds = 1;
  if (nearest_on() || boundary_nearest_) find_nearest();
  comm_timer_.start();
  MPI_Allreduce(&mine, &rounds, 1, MPI_INT, MPI_MAX, world);
  comm_timer_.stop();
  busy_.clear();
  if (rounds > 1)  // (one round, the usual step: every scope proposes in it)
    for (std::size_t s = 0; s < scopes_.size(); ++s)
      if (scopes_[s].substeps > 1) busy_.push_back(int(s));
  max_substeps_met_ = std::max(max_substeps_met_, double(rounds));
  // A round in which no scope of any rank is due proposes nothing and changes nothing: it is
  // skipped. Where one bubble sets hundreds of rounds, those were most of a dense column's
  // rounds, each a sweep of the busy scopes and a collective (T2 at 5 cm/s: 772 a step, 42
  // with a proposal). A scope of n sub-steps is due in round r when r n / R and (r + 1) n / R
  // differ in their integer parts (propose), i.e. for its k-th sub-step in round
  // ceil((k + 1) R / n) - 1; every scope is due in the last round.
  next_round_.assign(std::size_t(rounds), 0);
  for (const int s : busy_) {
    const int n = scopes_[std::size_t(s)].substeps;
    for (int k = 0; k < n; ++k) next_round_[std::size_t(((k + 1) * rounds + n - 1) / n - 1)] = 1;
  }
  // next_round_[r]: the first round from r on in which a scope of this rank is due
  next_round_[std::size_t(rounds - 1)] = rounds - 1;
  for (int r = rounds - 2; r >= 0; --r)
    next_round_[std::size_t(r)] = next_round_[std::size_t(r)] ? r : next_round_[std::size_t(r + 1)];
  const auto next_due = [&](int from) {
    if (from == rounds - 1) return from;  // (every rank is due in the last round)
    int mine_next = next_round_[std::size_t(from)], all_next = mine_next;
    comm_timer_.start();
    MPI_Allreduce(&mine_next, &all_next, 1, MPI_INT, MPI_MIN, world);
    comm_timer_.stop();
    return all_next;
  };
  for (int round = rounds > 1 ? next_due(0) : 0;; round = next_due(round + 1)) {
    // collisions of the earlier rounds may have sped bubbles up
    if (round > 0) fastest_ = fastest_stale_ ? fastest_speed() : std::sqrt(fastest2_);
    propose(round, rounds);
    resolve(round, rounds);
    if (round + 1 >= rounds) break;
  }
  shift_ = 0;
  timer_.stop();
}

namespace {
// Gauss-Legendre nodes and weights on [-1, 1], 12 points (half, symmetric)
constexpr double kGaussX[6] = {0.1252334085114689, 0.3678314989981802, 0.5873179542866175,
                               0.7699026741943047, 0.9041172563704749, 0.9815606342467192};
constexpr double kGaussW[6] = {0.2491470458134028, 0.2334925365383548, 0.2031674267230659,
                               0.1600783285433462, 0.1069393259953184, 0.0471753363865118};

// volume of the ball of radius r at the origin inside the box [lo, hi] (relative coordinates):
// 12 x 12 Gauss points over (z, y) of the exact chord length in x; used near edges and corners
double ball_in_box(double r, const double lo[3], const double hi[3]) {
  auto gauss = [](double a, double b, auto &&f) {
    const double m = 0.5 * (a + b), h = 0.5 * (b - a);
    double sum = 0;
    for (int k = 0; k < 6; ++k) sum += kGaussW[k] * (f(m - h * kGaussX[k]) + f(m + h * kGaussX[k]));
    return sum * h;
  };
  const double z0 = std::max(-r, lo[2]), z1 = std::min(r, hi[2]);
  if (z1 <= z0) return 0;
  return gauss(z0, z1, [&](double z) {
    const double rho = std::sqrt(std::max(0.0, r * r - z * z));
    const double y0 = std::max(-rho, lo[1]), y1 = std::min(rho, hi[1]);
    if (y1 <= y0) return 0.0;
    return gauss(y0, y1, [&](double y) {
      const double w = std::sqrt(std::max(0.0, rho * rho - y * y));
      return std::max(0.0, std::min(w, hi[0]) - std::max(-w, lo[0]));
    });
  });
}
}  // namespace

double FixDSMCBubble::scope_volume(const double *xi, double radius) const {
  // the part of the ball of radius Rs where bubble centres can be: inside the box, less a layer
  // of one radius at the walls (non-periodic faces; fix bubble/wall keeps the centres out of
  // it), so that the number density and the fraction near a wall count only what is
  // accessible: exact cap formula next to one wall, quadrature near edges and corners
  const double rs = pair_->scope();
  const double ball = 4.0 / 3.0 * M_PI * rs * rs * rs;
  double lo[3], hi[3], cap = 0;
  int near = 0;
  for (int d = 0; d < 3; ++d) {
    lo[d] = -2.0 * rs;
    hi[d] = 2.0 * rs;
    if (domain->periodicity[d]) continue;
    lo[d] = std::max(lo[d], domain->boxlo[d] + radius - xi[d]);
    hi[d] = std::min(hi[d], domain->boxhi[d] - radius - xi[d]);
    for (const double h : {-lo[d], hi[d]}) {
      const double a = rs - std::max(0.0, h);  // cap height beyond this face
      if (a > 0) {
        ++near;
        cap += M_PI * a * a * (3.0 * rs - a) / 3.0;
      }
    }
  }
  if (near == 0) return ball;
  const double vol = near == 1 ? ball - cap : ball_in_box(rs, lo, hi);
  return std::max(vol, 1e-3 * ball);
}

void FixDSMCBubble::build_scopes() {
  double **x = atom->x;
  const double *radius = atom->radius;
  scopes_.clear();
  scope_partners_.clear();
  scope_weights_.clear();
  // the seed's model tests the pair's positions, so its partners must be those within Rs now,
  // not at the last rebuild: it keeps a Verlet list of radius Rs + skin (Algorithm 3.1's
  // R_shell), complete within Rs until the next rebuild, and refuses a draw beyond Rs. The
  // impact model needs only who was within Rs (its density estimate)
  const double rs = pair_->scope();
  const double list_radius = uses_positions() ? rs + neighbor->skin : rs;
  pair_->bin_atoms(groupbit, list_radius);
  near_.clear();
  const bool nearest = nearest_on() || boundary_nearest_;
  double rmax = 0;
  if (nearest)
    for (int q = 0; q < atom->nlocal + atom->nghost; ++q) rmax = std::max(rmax, radius[q]);
  // bubbles of one size (here and in the ghosts): a partner's terms below are constants,
  // evaluated as the loops would evaluate them, and no partner's radius is read
  const int *mask = atom->mask;
  double r_one = -1;
  bool one_size = true;
  for (int q = 0; q < atom->nlocal + atom->nghost && one_size; ++q) {
    if (!(mask[q] & groupbit)) continue;
    if (r_one < 0) r_one = radius[q];
    one_size = radius[q] == r_one;
  }
  const double solid_one = 4.0 / 3.0 * M_PI * r_one * r_one * r_one;
  const double d2_one = 4.0 * r_one * r_one, d3_one = 8.0 * r_one * r_one * r_one;
  for (int b = 0; b < pair_->binned_count(); b++) {
    const int i = pair_->binned_index(b);
    if (i >= atom->nlocal) continue;
    // in id order: the draws then pick the same partner on any rank layout, and the fraction
    // is summed in the same order
    // (a Verlet list: scope_of marks the partners within Rs as it measures them)
    pair_->scope_of(i, candidates_, list_radius > rs ? rs : -1.0);
    if (candidates_.empty()) continue;
    Scope sc{i, int(scope_partners_.size()), 0, 1, 0, 0, 0, 0, 0, 0, -1, 0};
    // V_s, less the parts beyond non-periodic box faces
    const double vs = scope_volume(x[i], radius[i]);
    // scope fraction and Sauter mean diameter <d^3>/<d^2> (of i and its scope within Rs)
    double solid = 0, d2 = 4.0 * radius[i] * radius[i],
           d3 = 8.0 * radius[i] * radius[i] * radius[i];
    // (without a branch on "within Rs", which is a coin toss per partner: one partner at a time
    // with zero added for one beyond Rs, or for one size the count first, the same sums)
    const bool verlet = list_radius > rs;
    const std::size_t first = scope_partners_.size();
    scope_partners_.resize(first + candidates_.size());
    int *partner = scope_partners_.data() + first;
    int inside = 0;
    if (one_size) {
      for (std::size_t k = 0; k < candidates_.size(); ++k) {
        const uint64_t key = candidates_[k];
        partner[k] = PairDSMCBubble::index_of(key);
        inside += !verlet || (key & PairDSMCBubble::kInner);
      }
      for (int c = 0; c < inside; ++c) {
        solid += solid_one;
        d2 += d2_one;
        d3 += d3_one;
      }
    } else {
      for (std::size_t k = 0; k < candidates_.size(); ++k) {
        const uint64_t key = candidates_[k];
        const int j = PairDSMCBubble::index_of(key);
        partner[k] = j;
        const bool in = !verlet || (key & PairDSMCBubble::kInner);
        inside += in;
        const double r = radius[j];
        solid += in ? 4.0 / 3.0 * M_PI * r * r * r : 0.0;
        d2 += in ? 4.0 * r * r : 0.0;
        d3 += in ? 8.0 * r * r * r : 0.0;
      }
    }
    sc.inside = inside;
    sc.end = int(scope_partners_.size());
    sc.near_begin = sc.near_end = int(near_.size());
    if (nearest) {
      const double reach = radius[i] + rmax + neighbor->skin;
      for (int k = sc.begin; k < sc.end; ++k) {
        const int j = scope_partners_[std::size_t(k)];
        const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1], dz = x[j][2] - x[i][2];
        if (dx * dx + dy * dy + dz * dz < reach * reach) near_.push_back(k);
      }
      sc.near_end = int(near_.size());
    }
    const double phi = solid / vs, sauter = d3 / d2;
    const double g_mono = bubbly::dsmc::g0_ma_ahmadi(phi);
    // the weight depends on the partner only through its radius: computed again only when the
    // radius differs from the last partner's (once per scope when all bubbles are one size)
    double last_radius = -1, last_weight = 0;
    const std::size_t first_weight = scope_weights_.size();
    bool uniform = true;
    // pi d_ij^2 g_ij / V_s of a partner of radius rj
    auto pair_weight = [&](double rj) {
      const double dij = radius[i] + rj;
      const double gij = bubbly::dsmc::g0_santos(g_mono, phi, 2.0 * radius[i], 2.0 * rj, sauter);
      return M_PI * dij * dij * gij / vs;
    };
    if (one_size) {
      // the loop below with every radius r_one: one weight, summed over the partners within Rs
      const double w = pair_weight(r_one);
      sc.weight_max = std::max(sc.weight_max, w);
      for (int c = 0; c < sc.inside; ++c) sc.weight += w;
      scopes_.push_back(sc);
      continue;
    }
    for (int k = sc.begin; k < sc.end; ++k) {
      const int j = scope_partners_[std::size_t(k)];
      if (radius[j] != last_radius) {
        last_radius = radius[j];
        const double w = pair_weight(radius[j]);
        uniform = uniform && (k == sc.begin || w == last_weight);
        last_weight = w;
      }
      scope_weights_.push_back(last_weight);
      sc.weight_max = std::max(sc.weight_max, last_weight);
      // the seed's model: the weight of the partners within Rs (count_substeps' first test)
      const bool in = !verlet || (candidates_[std::size_t(k - sc.begin)] & PairDSMCBubble::kInner);
      sc.weight += in ? last_weight : 0.0;
    }
    // one weight for all (then weight_max): the next scope writes over this one's
    if (uniform)
      scope_weights_.resize(first_weight);
    else
      sc.weights = int(first_weight);
    scopes_.push_back(sc);
  }
  // built in bin order (the cells a scope reads stay in cache), kept in the order of the local
  // atoms: each step's sweeps then read i's velocity, position and id in memory order. No
  // result depends on the order of the scopes (each bubble collides at most once a pass)
  scope_order_.assign(std::size_t(atom->nlocal) + 1, 0);
  for (const auto &sc : scopes_) scope_order_[std::size_t(sc.i) + 1] += 1;
  for (std::size_t q = 1; q < scope_order_.size(); ++q) scope_order_[q] += scope_order_[q - 1];
  sorted_scopes_.resize(scopes_.size());
  for (const auto &sc : scopes_)
    sorted_scopes_[std::size_t(scope_order_[std::size_t(sc.i)]++)] = sc;
  scopes_.swap(sorted_scopes_);
}

double FixDSMCBubble::fastest_speed() {
  // of every local and ghost bubble: a bound of |v_i - v_j| for the proposals of a round
  double **v = atom->v;
  double vmax2 = 0;
  const int nall = atom->nlocal + atom->nghost;
  for (int q = 0; q < nall; ++q) vmax2 = std::max(vmax2, speed2(v[q]));
  fastest2_ = vmax2;
  fastest_stale_ = false;
  return std::sqrt(vmax2);
}

int FixDSMCBubble::count_substeps() {
  // n_i = ceil(f_i dt / local_step) from an upper bound of the collision frequency (Algorithm
  // 3.1 line 4), f_i = sum_j w_j |v_i - v_j| <= sqrt(W sum_j w_j |v_i - v_j|^2) (Cauchy-Schwarz,
  // w_j = pi d_ij^2 g_ij / V_s, W = sum w_j), which needs sums, not a root per partner: it
  // exceeds f_i by ~8% for Maxwellian velocities, so the sub-steps are a little shorter.
  // Two more limits for the seed's model, from |v_ij|max, the largest |v_i - v_j| over the
  // partners (Algorithm 3.1 line 7): R_s^new = max(|v_i|, |v_ij|max) dt / n_i, how far i and its
  // partners get in a sub-step, stays within Rs (every partner i could reach is in its scope);
  // and the acceptance c N_V / (2 V_s) w_j |g| dt / n_i over a Verlet list of N_V partners stays
  // below 1, so that no draw is capped. The partners, their weights and velocities are the same
  // on any rank layout, hence n_i too
  double **v = atom->v, **x = atom->x;
  const double dt = update->dt;
  const bool seed = uses_positions();
  const double reach = seed ? 1.0 / pair_->scope() : 0.0;
  const double factor = acceptance_factor();
  // a bound that visits no partner settles n_i = 1 for most bubbles of a dilute or slow system:
  // |v_i - v_j| <= |v_i| + max |v| (of this rank; over all ranks for the two limits, so that
  // they do not depend on the layout), with the scope's weight of the rebuild for f_i
  // LAMMPS's per-atom arrays are contiguous (see propose); kAhead partners ahead
  double *const v0 = atom->nmax > 0 ? v[0] : nullptr, *const x0 = atom->nmax > 0 ? x[0] : nullptr;
  constexpr int kAhead = 12;
  const double vmax = fastest_speed();
  fastest_ = vmax;
  double vmax_all = vmax;
  if (seed) MPI_Allreduce(&vmax, &vmax_all, 1, MPI_DOUBLE, MPI_MAX, world);
  int most = 1;
  for (auto &sc : scopes_) {
    const int i = sc.i;
    const double *vi = v[i];
    const double speed = std::sqrt(vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]);
    const int nscope = sc.end - sc.begin;
    // the largest acceptance and reach per unit of |v_ij|max dt (zero for the impact model)
    const double accept_per = seed ? factor * 0.5 * double(nscope) * sc.weight_max : 0.0;
    sc.relative = speed + vmax;
    sc.substeps = 1;
    sc.dt_sub = dt;
    const double loose = speed + vmax_all;
    if (sc.weight * (speed + vmax) * dt <= local_step_ && loose * dt * reach <= 1.0 &&
        accept_per * loose * dt <= 1.0)
      continue;
    if (seed) {
      // the seed's model reads each partner's position to keep those within Rs now; first a
      // pass over the velocities alone, all N_V partners counted: its |v_ij|max is the loop's
      // below (the same values in the same order), and sqrt(W_all sum_all w_j |v_i - v_j|^2)
      // bounds f_i (a superset of positive terms; the margins cover both sums' round-off and
      // the cancellation in the loop's expanded square). Where they settle n_i = 1, so would
      // the loop: the same n_i, without the positions
      double w_all = 0, t2 = 0, g2max = 0;
      for (int k = sc.begin; k < sc.end; ++k) {
        const double w = sc.weight_of(scope_weights_, k);
        // the partners are in id order, scattered in memory: their velocities fetched ahead
        if (k + kAhead < sc.end)
          __builtin_prefetch(v0 + 3 * std::ptrdiff_t(scope_partners_[std::size_t(k + kAhead)]));
        const double *vj = v[scope_partners_[std::size_t(k)]];
        const double g[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
        const double gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        w_all += w;
        t2 += w * gg;
        g2max = std::max(g2max, gg);
      }
      const double gmax = std::sqrt(g2max);
      const double eps = 4.0 * double(nscope + 8) * std::numeric_limits<double>::epsilon();
      const double bound2 = w_all * (1.0 + eps) *
                            (t2 * (1.0 + eps) + eps * w_all * (speed + vmax) * (speed + vmax));
      if (std::sqrt(bound2) * dt <= local_step_ * (1.0 - eps) &&
          std::max(speed, gmax) * dt * reach <= 1.0 && accept_per * gmax * dt <= 1.0) {
        sc.relative = gmax;
        continue;
      }
    }
    double s1[3] = {0, 0, 0}, s2 = 0, weight = sc.weight, g2max = 0;
    if (reach > 0) weight = 0;  // the seed's model: the partners within Rs now
    for (int k = sc.begin; k < sc.end; ++k) {
      double w = sc.weight_of(scope_weights_, k);
      const int j = scope_partners_[std::size_t(k)];
      if (k + kAhead < sc.end) {
        const auto ahead = 3 * std::ptrdiff_t(scope_partners_[std::size_t(k + kAhead)]);
        __builtin_prefetch(v0 + ahead);
        if (reach > 0) __builtin_prefetch(x0 + ahead);
      }
      if (reach > 0) {
        // a partner beyond Rs adds nothing: its weight taken as zero rather than skipped, so
        // that the loop has no branch to mispredict (the sums are those of the skipping loop
        // up to the sign of a zero, which changes no n_i)
        const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1], dz = x[j][2] - x[i][2];
        w = (dx * dx + dy * dy + dz * dz) * reach * reach < 1.0 ? w : 0.0;
        weight += w;
      }
      const double *vj = v[j];
      s1[0] += w * vj[0];
      s1[1] += w * vj[1];
      s1[2] += w * vj[2];
      s2 += w * (vj[0] * vj[0] + vj[1] * vj[1] + vj[2] * vj[2]);
      // |v_i - v_j|^2 as propose computes it, of every partner it may draw
      const double g[3] = {vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]};
      g2max = std::max(g2max, g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
    }
    const double gmax = std::sqrt(g2max);
    sc.relative = gmax;
    const double g2 = weight * (vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]) -
                      2.0 * (vi[0] * s1[0] + vi[1] * s1[1] + vi[2] * s1[2]) + s2;
    const double f = std::sqrt(std::max(0.0, weight * g2));
    const double n = std::max({std::ceil(f * dt / local_step_),
                               std::ceil(std::max(speed, gmax) * dt * reach),
                               std::ceil(accept_per * gmax * dt)});
    sc.substeps = std::max(1, int(std::min(n, double(max_substeps_))));
    sc.dt_sub = dt / sc.substeps;
    most = std::max(most, sc.substeps);
  }
  return most;
}

bool FixDSMCBubble::near_process_boundary(const double *xi) const {
  // within Rs of a face of this rank's sub-domain behind which another rank's bubbles lie: a
  // face inside the box, or a periodic box face when the rank does not span that axis
  const double rs = pair_->scope();
  for (int d = 0; d < 3; ++d) {
    const double lo = domain->sublo[d], hi = domain->subhi[d];
    const double tol = 1e-12 * domain->prd[d];
    const bool spans = lo - domain->boxlo[d] <= tol && domain->boxhi[d] - hi <= tol;
    const bool shared_lo = lo - domain->boxlo[d] > tol || (domain->periodicity[d] && !spans);
    const bool shared_hi = domain->boxhi[d] - hi > tol || (domain->periodicity[d] && !spans);
    if ((shared_lo && xi[d] - lo < rs) || (shared_hi && hi - xi[d] < rs)) return true;
  }
  return false;
}

void FixDSMCBubble::find_nearest() {
  // the nearest partner of the scope at the end of the step (the first in id order at equal
  // distance, so the same on any layout), kept if it overlaps, for bubbles of St < 1
  // (nearest_neighbour) or near a process boundary (boundary_nearest, seed §4.4.2)
  double **x = atom->x;
  const double *radius = atom->radius, *rmass = atom->rmass;
  nearest_.assign(scopes_.size(), -1);
  for (std::size_t s = 0; s < scopes_.size(); ++s) {
    const auto &sc = scopes_[s];
    const int i = sc.i;
    const double d = 2.0 * radius[i];
    const double rho = rmass[i] / (M_PI / 6.0 * d * d * d);
    const bool low_stokes = nearest_on() && stokes_number(d, rho) < 1.0;
    if (!low_stokes && !(boundary_nearest_ && near_process_boundary(x[i]))) continue;
    // the nearest of the scope overlaps only if it is one of those near at the rebuild; if it
    // is not among them, none overlaps: the same pair as a search of the whole scope
    int best = -1;
    double best2 = 0;
    for (int q = sc.near_begin; q < sc.near_end; ++q) {
      const int k = near_[std::size_t(q)];
      const int j = scope_partners_[std::size_t(k)];
      const double dx = x[j][0] - x[i][0], dy = x[j][1] - x[i][1], dz = x[j][2] - x[i][2];
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (best < 0 || r2 < best2) {
        best = k;
        best2 = r2;
      }
    }
    if (best < 0) continue;
    const double contact = radius[i] + radius[scope_partners_[std::size_t(best)]];
    if (best2 < contact * contact && best2 > 0) nearest_[s] = best;
  }
}

void FixDSMCBubble::propose(int round, int rounds) {
  double **v = atom->v;
  const tagint *tag = atom->tag;
  const bigint step = update->ntimestep;
  r123::Philox4x32 rng;
  proposals_.clear();
  double **x = atom->x;
  // positions at the end of this round: the end of the step less the way still to go with the
  // present velocities (Algorithm 3.1 line 18; zero for the last round and the impact model)
  const double back = time_left(round, rounds);
  const double factor = acceptance_factor();
  const double rs2 = pair_->scope() * pair_->scope();
  const uint32_t lo = uint32_t(step), hi = uint32_t(uint64_t(step) >> 32);
  // LAMMPS's per-atom arrays are contiguous: the prefetches below address a partner's velocity
  // and position without waiting for its row pointer
  double *const v0 = atom->nmax > 0 ? v[0] : nullptr, *const x0 = atom->nmax > 0 ? x[0] : nullptr;
  // The scopes in blocks: the draws and bounds of a block first, the partners the bound lets
  // through fetched ahead, then each scope in order as if alone. The partner is a random one of
  // ~10^2 in a list far larger than the caches, and waiting for it was a third of the time;
  // a block has several of these loads in flight, and three blocks are in flight at once (the
  // draws of one, the partner indices of the next, the partners of the third; with a block's
  // loads issued just before their use, waiting for the index and the partner was still ~40 %
  // of this function). The staged pick is made whenever the bound passes with the largest
  // acceptance of the block's staging, a superset of those the exact test in order reaches
  // (that largest value only grows): the same proposals, in the same order.
  // Before the last round only the scopes of several sub-steps can propose (busy_): where one
  // fast bubble sets many rounds, sweeping every scope in each was most of a dense column's
  // DSMC time. The same scopes in the same order propose either way.
  constexpr std::size_t kBlock = 16;
  struct Staged {
    r123::Philox4x32::ctr_type r;
    double u, bound, pfactor;
    std::size_t pick;  // SIZE_MAX: no partner read
  };
  // Three blocks in flight: the draws of block b + 2, the partner indices of b + 1 (fetched
  // while b + 2 drew) with their velocities and positions fetched ahead, and block b itself
  // (its partners fetched while b + 1 was handled)
  Staged staged_ring[3][kBlock];
  std::size_t scope_ring[3][kBlock], staged_count[3] = {0, 0, 0};
  const bool few = round + 1 < rounds;
  const std::size_t count = few ? busy_.size() : scopes_.size();
  const std::size_t blocks = (count + kBlock - 1) / kBlock;
  const auto stage = [&](std::size_t b) {
    Staged *staged = staged_ring[b % 3];
    std::size_t *staged_scope = scope_ring[b % 3];
    const std::size_t s0 = b * kBlock, s1 = std::min(count, s0 + kBlock);
    std::size_t m = 0;
    for (std::size_t q = s0; q < s1; ++q) {
      const std::size_t s = few ? std::size_t(busy_[q]) : q;
      const auto &sc = scopes_[s];
      // bubble i spreads its n_i sub-steps evenly over the rounds of this step
      // (every bubble proposes in a step of one round)
      if (rounds > 1 && round * sc.substeps / rounds == (round + 1) * sc.substeps / rounds)
        continue;
      const int i = sc.i;
      const int nscope = sc.end - sc.begin;
      // counter-based draws keyed on (seed, bubble id), counted by step and round
      const r123::Philox4x32::key_type key = {{seed_, uint32_t(tag[i])}};
      Staged &st = staged[m];
      staged_scope[m++] = s;
      st.r = rng({{lo, hi, uint32_t(2 * round), 0}}, key);
      // P_ij = N_s / V_s (pi d_ij^2 / 2) |g| g_ij dt_i with g_ij of Ma-Ahmadi (eq. 10) for one
      // size and Santos et al. (eq. 11) across sizes, folded into the partner's weight; the
      // acceptance is c P_ij, c the model's factor (acceptance_factor). Compared squared, so
      // that the root is taken only for a collision. Most draws are rejected by the bound
      // |g| <= |v_i| + max |v_j| before the partner is looked at; the bound never rejects a
      // draw the exact test would accept, nor hides a new largest acceptance (in the first
      // round |g| is bounded per scope by count_substeps: Scope::relative)
      st.pfactor = 0.5 * double(nscope) * sc.dt_sub;
      st.u = u01(st.r.v[1]);
      const double relative =
          round == 0 ? sc.relative
                     : std::sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]) +
                           fastest_;
      st.bound = factor * st.pfactor * sc.weight_max * relative * (1 + 1e-12);
      st.pick = SIZE_MAX;
      if (st.u < st.bound || st.bound * st.bound > max_probability2_) {
        st.pick = std::size_t(sc.begin + int(u01(st.r.v[0]) * double(nscope)));
        __builtin_prefetch(&scope_partners_[st.pick]);
      }
    }
    staged_count[b % 3] = m;
  };
  const auto fetch = [&](std::size_t b) {
    const Staged *staged = staged_ring[b % 3];
    for (std::size_t q = 0; q < staged_count[b % 3]; ++q)
      if (staged[q].pick != SIZE_MAX) {
        const auto j = std::size_t(scope_partners_[staged[q].pick]);
        __builtin_prefetch(v0 + 3 * j);
        if (uses_positions()) __builtin_prefetch(x0 + 3 * j);
      }
  };
  for (std::size_t b = 0; b < std::min<std::size_t>(2, blocks); ++b) stage(b);
  if (blocks > 0) fetch(0);
  for (std::size_t b = 0; b < blocks; ++b) {
    if (b + 2 < blocks) stage(b + 2);
    if (b + 1 < blocks) fetch(b + 1);
    const Staged *staged = staged_ring[b % 3];
    const std::size_t *staged_scope = scope_ring[b % 3];
    const std::size_t m = staged_count[b % 3];
    for (std::size_t q = 0; q < m; ++q) {
      const std::size_t s = staged_scope[q];
      const Staged &st = staged[q];
      const auto &sc = scopes_[s];
      const int i = sc.i;
      const r123::Philox4x32::key_type key = {{seed_, uint32_t(tag[i])}};
      const auto &r = st.r;
      const double pfactor = st.pfactor, u = st.u, bound = st.bound;
      bool accepted = false;
      int j = -1;
      double g[3] = {0, 0, 0}, g2 = 0, nc[3] = {0, 0, 0};
      if (u < bound || bound * bound > max_probability2_) {
        const std::size_t pick = st.pick;
        j = scope_partners_[pick];
        for (int d = 0; d < 3; ++d) g[d] = v[i][d] - v[j][d];
        g2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        const double pscale = factor * pfactor * sc.weight_of(scope_weights_, int(pick));
        if (!uses_positions()) {
          const double p2 = pscale * pscale * g2;
          max_probability2_ = std::max(max_probability2_, p2);
          accepted = g2 > 0 && u * u < p2;
        } else {
          // Algorithm 3.1 line 11: only a pair that approaches, (v_i - v_j).(r_i - r_j) < 0,
          // collides, along its line of centres n (from i to j) at the end of this round
          // (a partner of the Verlet list beyond Rs now is not in the scope: refused)
          for (int d = 0; d < 3; ++d) nc[d] = x[j][d] - x[i][d] + g[d] * back;
          const double gn = g[0] * nc[0] + g[1] * nc[1] + g[2] * nc[2];  // |r| (g.n)
          const double r2 = nc[0] * nc[0] + nc[1] * nc[1] + nc[2] * nc[2];
          const double p2 = pscale * pscale * g2;
          if (gn > 0 && r2 < rs2) max_probability2_ = std::max(max_probability2_, p2);
          accepted = gn > 0 && r2 < rs2 && u * u < p2;
          if (accepted) {
            const double len = std::sqrt(r2);
            for (double &c : nc) c /= len;
          }
        }
      }
      if (!accepted) {
        // Algorithm 3.1 lines 13-14: the nearest neighbour, if it overlaps and approaches, along
        // the line of centres; through the same conflict resolution as the random partners
        if (nearest_.empty() || nearest_[s] < 0) continue;
        const int jn = scope_partners_[std::size_t(nearest_[s])];
        double nn[3];
        for (int d = 0; d < 3; ++d) nn[d] = x[jn][d] - x[i][d] + (v[i][d] - v[jn][d]) * back;
        // (still overlapping at the end of this round: earlier rounds may have moved them)
        const double len = std::sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
        if (!(len > 0) || len >= atom->radius[i] + atom->radius[jn]) continue;
        for (double &c : nn) c /= len;
        const double gn = (v[i][0] - v[jn][0]) * nn[0] + (v[i][1] - v[jn][1]) * nn[1] +
                          (v[i][2] - v[jn][2]) * nn[2];
        if (gn <= 0) continue;
        const auto r2 = rng({{lo, hi, uint32_t(2 * round + 1), 0}}, key);
        const double prio = double(r2.v[0] >> 1) * 4194304.0 + double(uint64_t(tag[i]) & 4194303u);
        proposals_.push_back(Proposal{i, jn, prio, {nn[0], nn[1], nn[2]}, true});
        continue;
      }
      const auto r2 = rng({{lo, hi, uint32_t(2 * round + 1), 0}}, key);
      // priority: 31 random bits above the low 22 bits of the id, exact in a double, so equal
      // priorities need equal draws and ids equal modulo 2^22
      const double prio = double(r2.v[0] >> 1) * 4194304.0 + double(uint64_t(tag[i]) & 4194303u);
      Proposal prop{i, j, prio, {nc[0], nc[1], nc[2]}, false};
      if (!uses_positions()) {
        // the collision normal: for hard spheres, cos(n, g) has density 2 mu on (0, 1]
        const double gm = std::sqrt(g2);
        const double mu = std::sqrt(u01(r.v[2])), sn = std::sqrt(std::max(0.0, 1.0 - mu * mu));
        const double az = 2.0 * M_PI * u01(r.v[3]);
        const double gh[3] = {g[0] / gm, g[1] / gm, g[2] / gm};
        double a[3] = {0, 0, 0};
        a[std::fabs(gh[0]) < 0.9 ? 0 : 1] = 1.0;
        double e1[3] = {a[1] * gh[2] - a[2] * gh[1], a[2] * gh[0] - a[0] * gh[2],
                        a[0] * gh[1] - a[1] * gh[0]};
        const double e1n = std::sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
        for (double &c : e1) c /= e1n;
        const double e2[3] = {gh[1] * e1[2] - gh[2] * e1[1], gh[2] * e1[0] - gh[0] * e1[2],
                              gh[0] * e1[1] - gh[1] * e1[0]};
        for (int d = 0; d < 3; ++d)
          prop.n[d] = mu * gh[d] + sn * (std::cos(az) * e1[d] + std::sin(az) * e2[d]);
      }
      proposals_.push_back(prop);
    }
  }
}

void FixDSMCBubble::resolve(int round, int rounds) {
  double **v = atom->v;
  double **x = atom->x;
  // a collision of this round moves the pair with its new velocities for the rest of the step
  shift_ = time_left(round, rounds);
  const double *rmass = atom->rmass;
  const int *type = atom->type;
  const int nall = atom->nlocal + atom->nghost;
  // passes until every accepted proposal has collided or stopped approaching; the global
  // maximum priority always wins, so each pass makes progress
  // best_ holds -1 and impulse_ 0 for every atom between passes, so that a pass resets only
  // what it touched; both are indexed by local and ghost atoms
  if (best_.size() != std::size_t(nall)) best_.assign(std::size_t(nall), -1.0);
  if (impulse_.size() != std::size_t(4 * nall)) impulse_.assign(std::size_t(4 * nall), 0.0);
  if (moved_.size() != std::size_t(nall)) moved_.assign(std::size_t(nall), 0);
  for (int pass = 0;; ++pass) {
    // the proposals, and those with a ghost partner: without any of these on any rank, the
    // conflicts are all local and the priorities and impulses need no communication
    long long mine[2] = {(long long)proposals_.size(), 0}, all[2] = {0, 0};
    for (const auto &p : proposals_) mine[1] += p.j >= atom->nlocal;
    comm_timer_.start();
    MPI_Allreduce(mine, all, 2, MPI_LONG_LONG, MPI_SUM, world);
    comm_timer_.stop();
    if (all[0] == 0) return;
    const bool across = all[1] > 0;
    if (pass > 0) deferred_ += double(mine[0]);
    // (2) priorities: each bubble learns the best proposal that touches it, wherever made
    for (const auto &p : proposals_) {
      best_[std::size_t(p.i)] = std::max(best_[std::size_t(p.i)], p.prio);
      best_[std::size_t(p.j)] = std::max(best_[std::size_t(p.j)], p.prio);
    }
    if (across) {
      exchange_ = Exchange::priority;
      best_written_.clear();
      comm_timer_.start();
      comm->reverse_comm_fix(this, 2);
      comm->forward_comm_fix(this, 2);
      comm_timer_.stop();
    }

    // (3) the winners collide; a ghost partner's velocity change goes to its owner
    pending_.clear();
    ghost_kicked_.clear();
    for (const auto &p : proposals_) {
      if (best_[std::size_t(p.i)] != p.prio || best_[std::size_t(p.j)] != p.prio) {
        pending_.push_back(p);
        continue;
      }
      // a deferred pair may have been turned around by the collision that beat it
      const double gn = (v[p.i][0] - v[p.j][0]) * p.n[0] + (v[p.i][1] - v[p.j][1]) * p.n[1] +
                        (v[p.i][2] - v[p.j][2]) * p.n[2];
      if (gn <= 0) {
        dropped_ += 1;
        continue;
      }
      // the same additions whether j is here or elsewhere: results are bitwise independent of
      // the layout when the bubble ids are
      double dvi[3], dvj[3];
      bubbly::dsmc::hard_sphere_impulse(rmass[p.i], rmass[p.j],
                                        pair_->restitution(type[p.i], type[p.j]), p.n, v[p.i],
                                        v[p.j], dvi, dvj);
      const double old_i2 = speed2(v[p.i]);
      for (int d = 0; d < 3; ++d) v[p.i][d] += dvi[d];
      velocity_changed(old_i2, v[p.i]);
      mark_moved(p.i);
      if (shift_ != 0)
        for (int d = 0; d < 3; ++d) x[p.i][d] += dvi[d] * shift_;
      if (p.j < atom->nlocal) {
        const double old_j2 = speed2(v[p.j]);
        for (int d = 0; d < 3; ++d) v[p.j][d] += dvj[d];
        velocity_changed(old_j2, v[p.j]);
        mark_moved(p.j);
        if (shift_ != 0)
          for (int d = 0; d < 3; ++d) x[p.j][d] += dvj[d] * shift_;
      } else {
        for (int d = 0; d < 3; ++d) impulse_[std::size_t(4 * p.j + d)] = dvj[d];
        ghost_kicked_.push_back(p.j);
        remote_partners_ += 1;
        if (boundary_momentum_) {
          // i's side of a pair across a process boundary; j's owner books its side on arrival
          impulse_[std::size_t(4 * p.j + 3)] = double(comm->me + 1);
          const auto b = std::size_t(owner_[std::size_t(p.j)]);
          for (int d = 0; d < 3; ++d)
            boundary_momentum_sum_[3 * b + std::size_t(d)] += rmass[p.i] * dvi[d];
          boundary_collisions_[b] += 1;
        }
      }
      collisions_ += 1;
      if (p.nearest) nearest_collisions_ += 1;
      pair_collisions_[std::size_t(pair_index(type[p.i], type[p.j]))] += 1;
    }
    if (across) {
      exchange_ = Exchange::impulse;
      impulse_written_.clear();
      comm_timer_.start();
      comm->reverse_comm_fix(this, 5);
      comm_timer_.stop();
      // a zero added to -0.0 gives +0.0: such a bubble changed too (its ghosts keep the bits)
      const auto flips = [](double a, double b) {
        return a == 0 && std::signbit(a) && !std::signbit(b);
      };
      const auto apply = [&](int q) {
        double *dv = &impulse_[std::size_t(4 * q)];
        const bool kicked = dv[0] != 0 || dv[1] != 0 || dv[2] != 0;
        const double old2 = kicked ? speed2(v[q]) : 0.0;
        bool changed = kicked;
        for (int d = 0; d < 3; ++d) {
          changed = changed || flips(v[q][d], dv[d]);
          v[q][d] += dv[d];
        }
        if (kicked) velocity_changed(old2, v[q]);
        if (shift_ != 0)
          for (int d = 0; d < 3; ++d) {
            changed = changed || flips(x[q][d], dv[d] * shift_);
            x[q][d] += dv[d] * shift_;
          }
        if (changed) mark_moved(q);
        // at most one collision per bubble and pass, so the rank tag is that of its partner
        if (boundary_momentum_ && dv[3] > 0) {
          const auto a = std::size_t(dv[3]) - 1;
          for (int d = 0; d < 3; ++d)
            boundary_momentum_sum_[3 * a + std::size_t(d)] += rmass[q] * dv[d];
          boundary_collisions_[a] += 1;
        }
        for (int d = 0; d < 4; ++d) dv[d] = 0;
      };
      // the local bubbles the exchange reached and, at the step's first such pass, those with a
      // -0.0 (velocity; position when this round moves them), in the order of a sweep over all
      // (the boundary momentum is a sum), each once: every other one holds a zero impulse and
      // no -0.0, so that applying it would change nothing
      const int nlocal = atom->nlocal;
      applied_.clear();
      for (const int q : impulse_written_)
        if (q < nlocal) applied_.push_back(q);
      const bool scan_v = !signs_swept_, scan_x = shift_ != 0 && !positions_swept_;
      if (scan_v || scan_x) {
        const auto negative_zero = [](const double *a) {
          return (a[0] == 0 && std::signbit(a[0])) || (a[1] == 0 && std::signbit(a[1])) ||
                 (a[2] == 0 && std::signbit(a[2]));
        };
        for (int q = 0; q < nlocal; q++)
          if ((scan_v && negative_zero(v[q])) || (scan_x && negative_zero(x[q])))
            applied_.push_back(q);
        signs_swept_ = true;
        positions_swept_ = positions_swept_ || scan_x;
      }
      std::sort(applied_.begin(), applied_.end());
      applied_.erase(std::unique(applied_.begin(), applied_.end()), applied_.end());
      for (const int q : applied_) apply(q);
      // ghosts may have passed impulses on (several swaps): every ghost written is reset
      const auto clear_impulse = [&](int q) { std::fill_n(&impulse_[std::size_t(4 * q)], 4, 0.0); };
      for (const int q : ghost_kicked_) clear_impulse(q);
      for (const int q : impulse_written_)
        if (q >= nlocal) clear_impulse(q);
      // the communication set priorities of atoms no proposal here names
      for (const int q : best_written_) best_[std::size_t(q)] = -1.0;
      for (const auto &p : proposals_) best_[std::size_t(p.i)] = best_[std::size_t(p.j)] = -1.0;
    } else {
      for (const auto &p : proposals_) best_[std::size_t(p.i)] = best_[std::size_t(p.j)] = -1.0;
    }
    // ghosts take the new velocities for the next pass or round
    // (and the positions, when this round moved them)
    forward_velocities(shift_ != 0 ? 6 : 3);
    proposals_.swap(pending_);
  }
}

void FixDSMCBubble::forward_velocities(int size) {
  // the ghosts take their owners' new velocities (and positions); size 3 or 6 per atom
  const std::size_t nall = std::size_t(atom->nlocal + atom->nghost);
  if (moved_.size() != nall) moved_.assign(nall, 0);
  exchange_ = Exchange::velocity;
  comm_timer_.start();
  comm->forward_comm_fix(this, size + 1);
  comm_timer_.stop();
  for (const int q : moved_list_) moved_[std::size_t(q)] = 0;
  moved_list_.clear();
}

namespace {
// A sparse message of `per` values for each atom q of a swap's list of n for which
// send(q): the count k, then q and the values; or, when that is not shorter, -1 and the values
// of all n. Returns the doubles written.
template <class Send, class Put>
int pack_changes(int n, int per, double *buf, Send &&send, Put &&put) {
  // an empty list sends nothing (CommTiled sends what this returns to a receive of 0)
  if (n == 0) return 0;
  int k = 0;
  for (int q = 0; q < n; q++) k += send(q) ? 1 : 0;
  if (k * (per + 1) >= n * per) {
    buf[0] = -1;
    for (int q = 0; q < n; q++) put(q, &buf[1 + per * q]);
    return 1 + per * n;
  }
  buf[0] = double(k);
  double *out = buf + 1;
  for (int q = 0; q < n && k > 0; q++)
    if (send(q)) {
      out[0] = double(q);
      put(q, out + 1);
      out += per + 1;
      --k;
    }
  return int(out - buf);
}

// the other side: take(q, values) for every atom the message carries
template <class Take>
void unpack_changes(int n, int per, const double *buf, Take &&take) {
  if (n == 0) return;  // nothing was sent for an empty list
  if (buf[0] < 0) {
    for (int q = 0; q < n; q++) take(q, &buf[1 + per * q]);
    return;
  }
  const int k = int(buf[0]);
  for (int c = 0; c < k; c++) {
    const double *in = buf + 1 + std::ptrdiff_t(c) * (per + 1);
    take(int(in[0]), in + 1);
  }
}
}  // namespace

int FixDSMCBubble::pack_forward_comm(int n, int *list, double *buf, int pbc_flag, int *pbc) {
  if (exchange_ == Exchange::owner) {
    for (int q = 0; q < n; q++) buf[q] = owner_[std::size_t(list[q])];
    return n;
  }
  if (exchange_ == Exchange::priority)  // a ghost left at -1 has an owner at -1 (reverse first)
    return pack_changes(
        n, 1, buf, [&](int q) { return best_[std::size_t(list[q])] != -1.0; },
        [&](int q, double *out) { out[0] = best_[std::size_t(list[q])]; });
  double **v = atom->v, **x = atom->x;
  const auto send = [&](int q) { return send_all_ || moved_[std::size_t(list[q])] != 0; };
  if (shift_ != 0) {
    // positions as LAMMPS's own communication sends them (orthogonal box: + the image shift)
    double shift[3] = {0, 0, 0};
    if (pbc_flag) {
      shift[0] = pbc[0] * domain->xprd;
      shift[1] = pbc[1] * domain->yprd;
      shift[2] = pbc[2] * domain->zprd;
    }
    return pack_changes(n, 6, buf, send, [&](int q, double *out) {
      for (int d = 0; d < 3; ++d) {
        out[d] = v[list[q]][d];
        out[3 + d] = x[list[q]][d] + shift[d];
      }
    });
  }
  return pack_changes(n, 3, buf, send, [&](int q, double *out) {
    for (int d = 0; d < 3; ++d) out[d] = v[list[q]][d];
  });
}

void FixDSMCBubble::take_velocity(double *vq, const double *in) {
  // a ghost's velocity from its owner (a zero's sign too), the largest speed following it
  const bool changed = vq[0] != in[0] || vq[1] != in[1] || vq[2] != in[2];
  const double old2 = changed ? speed2(vq) : 0.0;
  for (int d = 0; d < 3; ++d) vq[d] = in[d];
  if (changed) velocity_changed(old2, vq);
}

void FixDSMCBubble::unpack_forward_comm(int n, int first, double *buf) {
  if (exchange_ == Exchange::owner) {
    for (int q = 0; q < n; q++) owner_[std::size_t(first + q)] = buf[q];
    return;
  }
  if (exchange_ == Exchange::priority) {
    unpack_changes(n, 1, buf, [&](int q, const double *in) {
      best_[std::size_t(first + q)] = in[0];
      best_written_.push_back(first + q);
    });
    return;
  }
  double **v = atom->v, **x = atom->x;
  // a ghost that changed passes it on to its own ghosts in a later swap (mark_moved)
  if (shift_ != 0) {
    unpack_changes(n, 6, buf, [&](int q, const double *in) {
      take_velocity(v[first + q], in);
      for (int d = 0; d < 3; ++d) x[first + q][d] = in[3 + d];
      mark_moved(first + q);
    });
    return;
  }
  unpack_changes(n, 3, buf, [&](int q, const double *in) {
    take_velocity(v[first + q], in);
    mark_moved(first + q);
  });
}

int FixDSMCBubble::pack_reverse_comm(int n, int first, double *buf) {
  if (exchange_ == Exchange::priority)
    return pack_changes(
        n, 1, buf, [&](int q) { return best_[std::size_t(first + q)] != -1.0; },
        [&](int q, double *out) { out[0] = best_[std::size_t(first + q)]; });
  // the impulses: a ghost with none adds nothing to its owner's zero (a zero's sign aside)
  const double *imp = impulse_.data();
  return pack_changes(
      n, 4, buf,
      [&](int q) {
        const double *dv = imp + 4 * std::ptrdiff_t(first + q);
        return dv[0] != 0 || dv[1] != 0 || dv[2] != 0 || dv[3] != 0;
      },
      [&](int q, double *out) {
        for (int d = 0; d < 4; ++d) out[d] = imp[4 * std::ptrdiff_t(first + q) + d];
      });
}

void FixDSMCBubble::unpack_reverse_comm(int n, int *list, double *buf) {
  if (exchange_ == Exchange::priority) {
    unpack_changes(n, 1, buf, [&](int q, const double *in) {
      best_[std::size_t(list[q])] = std::max(best_[std::size_t(list[q])], in[0]);
      best_written_.push_back(list[q]);
    });
    return;
  }
  // accumulate: with several swaps the target may itself be a ghost that passes it on
  unpack_changes(n, 4, buf, [&](int q, const double *in) {
    for (int d = 0; d < 4; ++d) impulse_[std::size_t(4 * list[q] + d)] += in[d];
    impulse_written_.push_back(list[q]);
  });
}

void FixDSMCBubble::find_owners() {
  // a ghost's owner is not stored by LAMMPS: every rank sends its own rank with the forward
  // communication (ghosts of ghosts pass on what they received), valid until the next rebuild
  const int nall = atom->nlocal + atom->nghost;
  owner_.assign(std::size_t(nall), double(comm->me));
  exchange_ = Exchange::owner;
  comm->forward_comm_fix(this, 1);
}

void FixDSMCBubble::post_run() {
  timer_.report(lmp, world, "dsmc/bubble (scopes, proposals, collisions)");
  comm_timer_.report(lmp, world, "dsmc/bubble communication (within the above)");
  scope_timer_.report(lmp, world, "dsmc/bubble scope rebuilds (within the above)");
  if (boundary_momentum_) report_boundary_momentum();
}

void FixDSMCBubble::report_boundary_momentum() {
  // the seed's eq. 12 per pair of ranks a < b: |p_a + p_b| / |p_a|, p_a the momentum a's
  // bubbles received in collisions with b's (seed Table 4: 0.3-5.7%; here round-off)
  const int np = comm->nprocs, me = comm->me;
  std::vector<double> mine(std::size_t(4 * np * np), 0.0), all(mine.size(), 0.0);
  for (int b = 0; b < np; ++b) {
    for (int d = 0; d < 3; ++d)
      mine[std::size_t(4 * (me * np + b) + d)] = boundary_momentum_sum_[std::size_t(3 * b + d)];
    mine[std::size_t(4 * (me * np + b) + 3)] = boundary_collisions_[std::size_t(b)];
  }
  MPI_Allreduce(mine.data(), all.data(), int(mine.size()), MPI_DOUBLE, MPI_SUM, world);
  if (me != 0) return;
  std::string text = fmt::format(
      "fix dsmc/bubble: momentum exchanged across process boundaries (seed eq. 12, Table 4)\n"
      "  boundary   collisions      |p_a| (N s)      |p_b| (N s)   % error |p_a+p_b|/|p_a|\n");
  double worst = 0;
  int pairs = 0;
  for (int a = 0; a < np; ++a)
    for (int b = a + 1; b < np; ++b) {
      const double *pa = &all[std::size_t(4 * (a * np + b))];
      const double *pb = &all[std::size_t(4 * (b * np + a))];
      if (pa[3] == 0 && pb[3] == 0) continue;
      const double na = std::sqrt(pa[0] * pa[0] + pa[1] * pa[1] + pa[2] * pa[2]);
      const double nb = std::sqrt(pb[0] * pb[0] + pb[1] * pb[1] + pb[2] * pb[2]);
      const double s[3] = {pa[0] + pb[0], pa[1] + pb[1], pa[2] + pb[2]};
      const double err = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) / na;
      worst = std::max(worst, err);
      ++pairs;
      text += fmt::format("  {:>3d} <-> {:<3d} {:>10.0f} {:>16.9e} {:>16.9e} {:>12.3e}\n", a, b,
                          pa[3], na, nb, 100.0 * err);
    }
  text += fmt::format("  {} boundaries with collisions; largest error {:.3e} %\n\n", pairs,
                      100.0 * worst);
  utils::logmesg(lmp, text);
}

void FixDSMCBubble::write_restart(FILE *fp) {
  // the totals of all ranks (sums, and maxima for the largest P_ij and sub-step count), kept by
  // rank 0 after a restart; the per-boundary sums belong to a layout and are not kept
  const std::size_t np = pair_collisions_.size();
  std::vector<double> mine = {collisions_, remote_partners_, deferred_, dropped_,
                              nearest_collisions_};
  mine.insert(mine.end(), pair_collisions_.begin(), pair_collisions_.end());
  std::vector<double> all(mine.size(), 0.0);
  MPI_Allreduce(mine.data(), all.data(), int(mine.size()), MPI_DOUBLE, MPI_SUM, world);
  double maxima[2] = {max_probability2_, max_substeps_met_}, all_max[2] = {0, 0};
  MPI_Allreduce(maxima, all_max, 2, MPI_DOUBLE, MPI_MAX, world);
  if (comm->me != 0) return;
  std::vector<double> list = {double(np), all_max[0], all_max[1]};
  list.insert(list.end(), all.begin(), all.end());
  int size = int(list.size() * sizeof(double));
  fwrite(&size, sizeof(int), 1, fp);
  fwrite(list.data(), sizeof(double), list.size(), fp);
}

void FixDSMCBubble::restart(char *buf) {
  auto *list = reinterpret_cast<double *>(buf);
  const std::size_t np = std::size_t(list[0]);
  if (np != pair_collisions_.size())
    error->all(FLERR, fmt::format("Fix dsmc/bubble: the restart file counts {} type pairs, this "
                                  "system has {}",
                                  np, pair_collisions_.size()));
  const bool root = comm->me == 0;
  max_probability2_ = list[1];
  max_substeps_met_ = list[2];
  collisions_ = root ? list[3] : 0.0;
  remote_partners_ = root ? list[4] : 0.0;
  deferred_ = root ? list[5] : 0.0;
  dropped_ = root ? list[6] : 0.0;
  nearest_collisions_ = root ? list[7] : 0.0;
  for (std::size_t k = 0; k < np; ++k) pair_collisions_[k] = root ? list[8 + k] : 0.0;
}

int FixDSMCBubble::pair_index(int a, int b) const {
  if (a > b) std::swap(a, b);
  const int nt = atom->ntypes;
  // row-major upper triangle, 1-based types
  return (a - 1) * nt - (a - 1) * (a - 2) / 2 + (b - a);
}

double FixDSMCBubble::compute_vector(int n) {
  if (n >= 6) {
    const std::size_t k = std::size_t(n - 6);
    double mine = k < pair_collisions_.size() ? pair_collisions_[k] : nearest_collisions_, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, world);
    return all;
  }
  // 1 collisions since the fix was defined, 2 of them with a ghost partner, 3 the largest
  // P_ij of one sub-step (> 1: max_substeps too small), 4 the most sub-steps of a step,
  // 5 proposals deferred by a conflict, 6 deferred proposals dropped as no longer approaching
  const double mine[6] = {collisions_,       remote_partners_, std::sqrt(max_probability2_),
                          max_substeps_met_, deferred_,        dropped_};
  double all = 0;
  const bool is_max = n == 2 || n == 3;
  MPI_Allreduce(&mine[n], &all, 1, MPI_DOUBLE, is_max ? MPI_MAX : MPI_SUM, world);
  return all;
}
