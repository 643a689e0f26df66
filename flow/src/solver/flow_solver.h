// The volume-averaged liquid (seed eqs. 3-5) on the staggered grid: its state (face velocities,
// pressure, liquid fraction and its history, the bubbles' momentum source), the discrete
// operators every scheme shares (convection, Barton's or another, and the stress of eq. 5,
// continuity, halos and boundary ghosts, the pressure Poisson solver) and the step that wraps a
// time scheme (solver/scheme.h: the projection or SIMPLE, picked once at construction).
#pragma once

#include <mpi.h>

#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "grid/boundary.h"
#include "grid/field.h"
#include "grid/halo.h"
#include "solver/pressure_solver.h"

namespace bubbly::flow {
class Scheme;
}

namespace bubbly::flow {

// the face value of the convected velocity (stencils.h, [solver] convection)
enum class Convection { barton, central, quick };

struct FlowSettings {
  std::array<int, 3> cells{};
  std::array<double, 3> spacing{};
  std::array<double, 3> origin{};
  double density = 1.0;
  double viscosity = 1.0;  // dynamic, Pa s
  std::array<double, 3> gravity{0, 0, 0};
  Convection convection = Convection::barton;
  bool vreman = false;  // Vreman sub-grid model (seed eq. 7)
  double vreman_cs = 0.1;
  double dt = 0;
  double pressure_tolerance = 1e-8;
  int pressure_max_iterations = 500;
  // projection only: the liquid takes the pressure increment of a step with weight 1 (the
  // mixture's) instead of eps_f, i.e. also the gas's share, which the bubbles' lagged reaction
  // would hand it one flow step late; stable at any gas fraction (docs/case-file.md,
  // "Coupled runs"). Coupled runs turn it on ([coupling] gas_pressure = "implicit").
  bool mixture_pressure = false;
  // with mixture_pressure only: the gas's volume flux in continuity also moves with the step's
  // change of the liquid velocity, d eps_l/dt + div(eps_f u) + b div((1 - eps_f)(u - u^n)) = 0
  // on the inner faces, b the BDF weight of the newest level ([coupling] gas_flux = "implicit",
  // docs/case-file.md, "Coupled runs")
  bool implicit_gas_flux = false;
  std::string pressure_preconditioner = "multigrid";  // multigrid | amg
  std::string pressure_solver = "cg";                 // cg | gmres
  Boundaries boundaries;
  // "projection" (explicit AB2 + pressure projection) or "simple" (implicit backward Euler,
  // SIMPLE outer iterations, seed §3.3.1)
  std::string scheme = "projection";
  std::string momentum_solver = "bicgstab";
  double momentum_tolerance = 1e-8;
  int momentum_max_iterations = 200;
  double simple_tolerance = 1e-6;
  int simple_max_iterations = 50;
  double relax_velocity = 0.7, relax_pressure = 0.3;
};

struct StepReport {
  int pressure_iterations = 0;
  double pressure_residual = 0;
  double max_divergence = 0;  // after the projection, 1/s, all ranks
  double cfl = 0;             // max |u_d| dt / dx_d, all ranks
  double change = 0;          // max |u^{n+1} - u^n| / dt, all ranks (steady-state measure)
  // liquid volume flux out through each face, m^3/s (eps_f u . n summed over the face; index
  // 2 d + side), all ranks; zero unless the case has an inflow or an outlet
  std::array<double, 6> outflow{};
  // the cell (global indices) of the largest CFL number; finite: every velocity is a number
  std::array<int, 3> cfl_cell{};
  bool finite = true;
  // SIMPLE: outer iterations, the largest Belos iteration count of the last momentum solves,
  // and the relative mass residual and velocity change of the last outer iteration
  int outer_iterations = 0;
  int momentum_iterations = 0;
  double outer_mass_residual = 0;
  double outer_change = 0;
};

// Wall seconds spent in each phase of step(), summed over the steps (this rank).
struct PhaseTimes {
  double momentum = 0, halo = 0, pressure = 0, correction = 0;
  // the new liquid fraction's halos, and the pressure operator and its preconditioner
  // refreshed for new weights (liquid fraction, SIMPLE's eps_f^2 / a_P)
  double operator_refresh = 0;
};

class FlowSolver {
 public:
  static constexpr int kHalo = 3;  // Barton's stencil reaches two faces; seed §6.2 keeps three

  FlowSolver(MPI_Comm comm, const std::vector<IndexBox> &boxes, const FlowSettings &s);
  ~FlowSolver();
  // One time step dt of the scheme: eps() holds the new liquid fraction, force() Phi.
  StepReport step();

  Field &u() { return u_; }
  Field &v() { return v_; }
  Field &w() { return w_; }
  Field &p() { return p_; }
  // Momentum source Phi of seed eq. 4 at the faces (component c at the c-faces), N/m^3, held
  // for the next step (explicit, seed §3.3.1); zero unless the caller sets it.
  Field &force(int component) { return force_[std::size_t(component)]; }
  // Sets force() from forces per cell (N/m^3 over the owned cells, component-major in
  // `cell_force`, owned-box order): each cell gives half to each of its two faces along the
  // component, all of it to the inner face when the other is on the domain boundary, so the
  // total force on the faces equals the total over the cells (round-off).
  void set_cell_forces(const std::array<std::vector<double>, 3> &cell_force);
  // mu + mu_T of the last step, Pa s (cell-centred)
  const Field &effective_viscosity() const { return mu_eff_; }
  // Liquid fraction eps_l of the next time level (cell-centred, owned cells); 1 by default.
  Field &eps() { return eps_; }
  const Field &eps_previous() const { return eps_old_; }
  // Makes the current eps() also the previous level (initial data: no d eps/dt at step 1).
  void accept_liquid_fraction() {
    eps_old_ = eps_;
    eps_older_ = eps_;
    weights_current_ = false;
    bdf2_ = false;
  }
  const Padded &layout() const { return halo_.layout(); }
  // Fills halos and boundary ghosts after the velocity was set from outside (initial data).
  void refresh();
  double time() const { return time_; }
  // Everything step() depends on, by name, over the owned cells: velocity, pressure, the
  // projection potential (the next solve's initial guess) and the AB2 history.
  std::vector<std::pair<std::string, Field *>> state();
  // After a restart has filled state(): sets the clock and unpacks what state() packed.
  void set_clock(double time, long steps) {
    time_ = time;
    steps_ = steps;
    weights_current_ = false;  // a restored liquid fraction must reach the pressure matrix
    bdf2_ = steps > 0;
    move_outlet_faces(/*pack=*/false);
  }
  long steps() const { return steps_; }
  const PhaseTimes &times() const { return times_; }

 private:
  // R(u, eps_level) of every unknown face: convection ([solver] convection), viscous stress
  // and sources
  void momentum_rhs(Field &ru, Field &rv, Field &rw, const Field &eps_level);
  // the time scheme (scheme.h), picked once from FlowSettings::scheme; it works on the state
  // and operators below
  friend class ProjectionScheme;
  friend class SimpleScheme;
  std::unique_ptr<Scheme> scheme_;
  // max divergence, CFL (and where), finiteness; all ranks
  void measure(StepReport &rep);
  // face of component `comp` that this rank solves for: owned and not a prescribed boundary
  // face, or an outlet face on the high boundary (kept in the first ghost layer)
  bool unknown_face(int comp, int i, int j, int k) const;
  // the box holding this rank's unknown faces of component `comp` (filter with unknown_face)
  IndexBox face_box(int comp) const;
  bool outlet_high(int d) const {
    return !s_.boundaries.periodic(d) && s_.boundaries.has_outlet(d, 1);
  }
  // Copies the outlet faces on high boundaries (and their AB2 history) to or from
  // outlet_state_, at the cells next to them, so that a checkpoint of owned cells keeps them.
  void move_outlet_faces(bool pack);
  void boundary_fluxes(StepReport &rep) const;
  double mass_residual(int i, int j, int k) const;
  // the same at storage offset o of an owned cell (the hot loops)
  double mass_residual_at(std::ptrdiff_t o) const;
  // storage offsets of this rank's unknown faces of each component (face_box + unknown_face),
  // built once: the predictor and corrector loop over them
  const std::vector<std::ptrdiff_t> &unknown_faces(int comp);
  std::array<std::vector<std::ptrdiff_t>, 3> unknown_faces_;
  bool unknown_faces_built_ = false;
  // Solves the pressure (correction) equation, operator as set, right-hand side rhs_, into
  // phi_ with its halos and ghosts filled; the solver's iterations and residual go to rep.
  void solve_pressure(StepReport &rep);
  void viscosity_and_divergence();
  // implicit_gas_flux: the BDF weight b of the newest gas fraction (1, then 3/2), and the
  // pressure operator's face weights 1 + b m_f (1 - eps_f) / eps_f from eps_ (halo filled) into
  // flux_weight_, m_f = 1 on inner (and periodic) faces, 0 on the domain's boundary faces
  double gas_flux_share() const { return bdf2_ ? 1.5 : 1.0; }
  void set_gas_flux_weights();
  void refresh_liquid_fraction();

  MPI_Comm comm_;
  FlowSettings s_;
  HaloExchange halo_;
  // the boundary ghost fills of this layout, recorded once (boundary.h)
  std::array<GhostPlan, 3> velocity_ghosts_;
  GhostPlan pressure_ghosts_, eps_ghosts_, phi_ghosts_;
  void fill_velocity_ghosts() {
    velocity_ghosts_[0].apply(u_);
    velocity_ghosts_[1].apply(v_);
    velocity_ghosts_[2].apply(w_);
  }
  Field u_, v_, w_, p_, phi_, rhs_, eps_, eps_old_, eps_older_, mu_eff_, div_;
  Field ru_, rv_, rw_, ru_old_, rv_old_, rw_old_;
  std::array<Field, 3> force_;
  Field u_prev_, v_prev_, w_prev_;     // u^n, for the steady-state measure
  // implicit_gas_flux: m_f by component (1 on inner and periodic faces), the face weights of
  // the pressure operator, and the share b they were made with (0: not yet)
  std::array<Field, 3> inner_face_, flux_weight_;
  double flux_weight_share_ = 0;
  // momentum_rhs's scratch: the convective and viscous fluxes at the low flux faces along one
  // axis, and the viscous sum of a component
  Field flux_conv_, flux_stress_, diff_sum_;
  std::array<Field, 6> outlet_state_;  // u, v, w, ru_old, rv_old, rw_old at high outlet faces
  bool open_ = false;                  // some face is an inflow or an outlet
  std::unique_ptr<PressureSolver> pressure_;
  double time_ = 0;
  long steps_ = 0;
  PhaseTimes times_;
  bool weights_current_ = false;  // the pressure matrix holds the weights of eps_
  bool bdf2_ = false;             // eps_older_ holds eps^{n-1}
};

}  // namespace bubbly::flow
