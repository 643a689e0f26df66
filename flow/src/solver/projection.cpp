// The explicit projection scheme for the volume-averaged liquid (seed eqs. 3-5):
// Adams-Bashforth-2 momentum with the case's convection (Barton's by default; stencils.h) and
// central viscous stresses (FlowSolver::momentum_rhs), then an incremental pressure correction
// whose Poisson solve makes the liquid continuity hold to the solver tolerance in every cell.
#include <algorithm>
#include <cmath>

#include "solver/scheme.h"

namespace bubbly::flow {

class ProjectionScheme final : public Scheme {
 public:
  explicit ProjectionScheme(FlowSolver &f) : f_(f) {}
  void advance(StepReport &rep) override;

 private:
  FlowSolver &f_;
};

std::unique_ptr<Scheme> make_projection_scheme(FlowSolver &f) {
  return std::make_unique<ProjectionScheme>(f);
}

void ProjectionScheme::advance(StepReport &rep) {
  const double dt = f_.s_.dt;
  const auto h = f_.s_.spacing;
  const IndexBox &own = f_.halo_.layout().owned;
  PhaseClock clock;
  int changed = 0;
  coupler::for_each_cell(own, [&](int i, int j, int k) {
    if (f_.eps_(i, j, k) != f_.eps_old_(i, j, k)) changed = 1;
  });
  MPI_Allreduce(MPI_IN_PLACE, &changed, 1, MPI_INT, MPI_MAX, f_.comm_);
  if (f_.s_.implicit_gas_flux) {
    // the gas moves with the liquid's increment: weights 1 + b m_f (1 - eps_f) / eps_f
    if (changed || !f_.weights_current_ || f_.flux_weight_share_ != f_.gas_flux_share()) {
      f_.set_gas_flux_weights();
      f_.pressure_->set_face_weights(
          {&f_.flux_weight_[0], &f_.flux_weight_[1], &f_.flux_weight_[2]});
      f_.weights_current_ = true;
    }
    // u^n on every face, halos included (they hold u^n since the last step's refresh)
    f_.u_prev_ = f_.u_;
    f_.v_prev_ = f_.v_;
    f_.w_prev_ = f_.w_;
  } else if (f_.s_.mixture_pressure) {
    // the mixture's weight 1 on every face: the operator does not change with eps_l
    if (!f_.weights_current_) {
      Field ones(f_.halo_.layout(), 1.0);
      f_.pressure_->set_liquid_fraction(ones);
      f_.weights_current_ = true;
    }
  } else if (changed || !f_.weights_current_) {
    f_.pressure_->set_liquid_fraction(f_.eps_);
    f_.weights_current_ = true;
  }
  clock.lap(f_.times_.operator_refresh);
  f_.momentum_rhs(f_.ru_, f_.rv_, f_.rw_, f_.eps_old_);
  // Adams-Bashforth 2 (forward Euler on the first step)
  const double a = f_.steps_ == 0 ? 1.0 : 1.5, b = f_.steps_ == 0 ? 0.0 : -0.5;
  std::array<Field *, 3> vel{&f_.u_, &f_.v_, &f_.w_};
  std::array<Field *, 3> r{&f_.ru_, &f_.rv_, &f_.rw_};
  std::array<Field *, 3> r_old{&f_.ru_old_, &f_.rv_old_, &f_.rw_old_};
  double change = 0;
  // (eps u)* = eps_f^n u^n + dt AB2(R) - dt eps_f^{n+1} grad p^n / rho, stored as
  // u* = (eps u)* / eps_f^{n+1}
  std::array<Field *, 3> prev{&f_.u_prev_, &f_.v_prev_, &f_.w_prev_};
  const Padded &L = f_.halo_.layout();
  for (int c = 0; c < 3; ++c) {
    const std::size_t cc = std::size_t(c);
    const std::ptrdiff_t sc = L.stride(c);
    double *q = vel[cc]->data(), *qp = prev[cc]->data();
    const double *ra = r[cc]->data(), *rb = r_old[cc]->data();
    const double *eo = f_.eps_old_.data(), *en = f_.eps_.data(), *pp = f_.p_.data();
    for (const std::ptrdiff_t o : f_.unknown_faces(c)) {
      const double e_old = 0.5 * (eo[o] + eo[o - sc]);
      const double e_new = 0.5 * (en[o] + en[o - sc]);
      qp[o] = q[o];
      // incremental pressure correction: the old pressure gradient is in the predictor, the
      // projection adds only its change (second-order splitting error instead of first)
      const double grad_p = (pp[o] - pp[o - sc]) / h[cc];
      q[o] = (e_old * q[o] + dt * (a * ra[o] + b * rb[o])) / e_new - dt * grad_p / f_.s_.density;
    }
  }
  for (int c = 0; c < 3; ++c) std::swap(*r[std::size_t(c)], *r_old[std::size_t(c)]);
  clock.lap(f_.times_.momentum);
  f_.halo_.exchange({&f_.u_, &f_.v_, &f_.w_});
  f_.fill_velocity_ghosts();
  clock.lap(f_.times_.halo);

  // projection (continuity, seed eq. 3): div(w_f grad phi) = (div(eps_f u*) + d eps/dt) / dt,
  // eps_f u = eps_f u* - dt w_f grad(phi), p^{n+1} = p^n + rho phi. w_f = eps_f is seed eq. 4
  // as written; w_f = 1 (mixture_pressure) lets the liquid take the gas's share
  // (1 - eps_f) grad(p^{n+1} - p^n) of the increment now rather than through the bubbles'
  // reaction of the next step: the same steady state, and a pressure mode no longer grows by
  // eps_g / eps_l per step (it decays as sqrt(eps_g), docs/case-file.md). implicit_gas_flux
  // adds b div((1 - eps_f)(u - u^n)) to the residual (mass_residual_at) and w_f becomes
  // 1 + b m_f (1 - eps_f) / eps_f: the gas moves with the step's velocity change, which the
  // lagged d eps/dt answers one step late (a period-two mode above eps_g / eps_l ~ 0.5)
  coupler::for_each_row(own, [&](int j, int k) {
    const std::ptrdiff_t row = std::ptrdiff_t(L.index(own.lo[0], j, k));
    double *rhs = f_.rhs_.data();
    for (std::ptrdiff_t o = row; o < row + own.extent(0); ++o) rhs[o] = f_.mass_residual_at(o) / dt;
  });
  f_.solve_pressure(rep);
  clock.lap(f_.times_.pressure);
  for (int c = 0; c < 3; ++c) {
    const std::size_t cc = std::size_t(c);
    const std::ptrdiff_t sc = L.stride(c);
    double *q = vel[cc]->data();
    const double *qp = prev[cc]->data(), *ph = f_.phi_.data(), *en = f_.eps_.data();
    for (const std::ptrdiff_t o : f_.unknown_faces(c)) {
      const double grad = (ph[o] - ph[o - sc]) / h[cc];
      q[o] -= f_.s_.mixture_pressure ? dt * grad / (0.5 * (en[o] + en[o - sc])) : dt * grad;
      change = std::max(change, std::fabs(q[o] - qp[o]) / dt);
    }
  }
  coupler::for_each_cell(
      own, [&](int i, int j, int k) { f_.p_(i, j, k) += f_.s_.density * f_.phi_(i, j, k); });
  f_.refresh();

  clock.lap(f_.times_.correction);
  rep.change = change;
}

}  // namespace bubbly::flow
