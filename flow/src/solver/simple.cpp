// The SIMPLE scheme of seed §3.3.1 (Patankar 1980) for the volume-averaged liquid (eqs. 3-5):
// backward Euler in time, momentum per component with an implicit 7-point matrix (upwind
// convection + central diffusion) and the case's convection scheme (Barton's by default)
// through deferred correction, then a pressure correction with the coefficients d = eps_f / a_P
// of the momentum diagonals. Written in delta form: A (u - u^k) = r(u^k), r the full residual of
// the discrete momentum equation (that convection, the whole stress of eq. 5, Phi, gravity,
// pressure) at the outer iterate u^k, A its upwind/central approximation; at convergence r = 0,
// so the converged answer is that scheme's backward-Euler solution while the matrix stays an
// M-matrix.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "solver/linear_system.h"
#include "solver/scheme.h"

namespace bubbly::flow {

class SimpleScheme final : public Scheme {
 public:
  // numbers the unknown faces and makes the three momentum systems
  explicit SimpleScheme(FlowSolver &f);
  void advance(StepReport &rep) override;

 private:
  // Assembles the momentum matrix of component c (upwind convection + central diffusion +
  // backward Euler, under-relaxed) and the residual r of the current iterate at its rows.
  void assemble_momentum(int c, std::vector<double> &r);

  FlowSolver &f_;
  // global ids of the unknown faces (halo filled, -1 elsewhere), the relaxed momentum
  // diagonal a_P / alpha_u, the correction coefficients eps_f / a_P and the pressure-correction
  // face weights eps_f^2 / a_P, per component
  std::array<Field, 3> face_id_, face_coef_, face_weight_;
  std::array<std::vector<std::array<int, 3>>, 3> face_rows_;
  std::array<std::unique_ptr<SparseSystem>, 3> momentum_;
};

std::unique_ptr<Scheme> make_simple_scheme(FlowSolver &f) {
  return std::make_unique<SimpleScheme>(f);
}

SimpleScheme::SimpleScheme(FlowSolver &solver) : f_(solver) {
  // Unknown faces follow the positive-owner rule of seed §4.2 (a face belongs to the rank of
  // the cell on its positive side; an outlet face on a high boundary to the rank of the cell
  // below it): the same faces the projection updates. Their global ids reach the neighbours
  // through the halo, as the pressure matrix's cell ids do.
  const Padded &L = f_.halo_.layout();
  for (int c = 0; c < 3; ++c) {
    const std::size_t cc = std::size_t(c);
    face_id_[cc] = Field(L, -1.0);
    face_coef_[cc] = Field(L, 0.0);
    face_weight_[cc] = Field(L, 0.0);
    face_rows_[cc].clear();
    coupler::for_each_cell(f_.face_box(c), [&](int i, int j, int k) {
      if (f_.unknown_face(c, i, j, k)) face_rows_[cc].push_back({i, j, k});
    });
    long long n = (long long)face_rows_[cc].size(), first = 0;
    MPI_Exscan(&n, &first, 1, MPI_LONG_LONG, MPI_SUM, f_.comm_);
    int rank = 0;
    MPI_Comm_rank(f_.comm_, &rank);
    if (rank == 0) first = 0;
    for (std::size_t r = 0; r < face_rows_[cc].size(); ++r) {
      const auto &f = face_rows_[cc][r];
      face_id_[cc](f[0], f[1], f[2]) = double(first + (long long)r);
    }
    momentum_[cc] =
        std::make_unique<SparseSystem>(f_.comm_, n, first, 7, f_.s_.momentum_solver,
                                       f_.s_.momentum_tolerance, f_.s_.momentum_max_iterations);
  }
  f_.halo_.exchange({&face_id_[0], &face_id_[1], &face_id_[2]});
}

void SimpleScheme::assemble_momentum(int c, std::vector<double> &r) {
  const std::size_t cc = std::size_t(c);
  const Padded &L = f_.halo_.layout();
  const auto h = f_.s_.spacing;
  const double dt = f_.s_.dt, inv_rho = 1.0 / f_.s_.density;
  const std::array<std::ptrdiff_t, 3> st{L.stride(0), L.stride(1), L.stride(2)};
  const std::array<const Field *, 3> vel{&f_.u_, &f_.v_, &f_.w_};
  const std::array<const Field *, 3> res{&f_.ru_, &f_.rv_, &f_.rw_};
  const std::array<const Field *, 3> prev{&f_.u_prev_, &f_.v_prev_, &f_.w_prev_};
  const double *ep = f_.eps_.data(), *eo = f_.eps_old_.data(), *mu = f_.mu_eff_.data();
  const double *qd = vel[cc]->data(), *qn = prev[cc]->data(), *rd = res[cc]->data();
  const double *pd = f_.p_.data(), *id = face_id_[cc].data();
  double *coef = face_coef_[cc].data(), *weight = face_weight_[cc].data();
  const std::ptrdiff_t sc = st[cc];
  const double alpha = f_.s_.relax_velocity;
  SparseSystem &A = *momentum_[cc];
  r.resize(face_rows_[cc].size());
  for (std::size_t row = 0; row < face_rows_[cc].size(); ++row) {
    const std::array<int, 3> f = face_rows_[cc][row];
    const std::ptrdiff_t o = std::ptrdiff_t(L.index(f[0], f[1], f[2]));
    const double e_new = 0.5 * (ep[o] + ep[o - sc]), e_old = 0.5 * (eo[o] + eo[o - sc]);
    long long cols[7];
    double vals[7];
    int n = 1;
    cols[0] = (long long)id[o];
    double diag = e_new / dt;
    for (int d = 0; d < 3; ++d) {
      const std::size_t dd = std::size_t(d);
      if (f_.s_.cells[dd] == 1) continue;  // a 2D case: nothing varies along d
      const std::ptrdiff_t sd = st[dd];
      const double *ad = vel[dd]->data();
      const double ih = 1.0 / h[dd];
      double hi_vel, lo_vel, hi_eps, lo_eps, k_hi, k_lo;
      if (d == c) {
        hi_vel = 0.5 * (ad[o] + ad[o + sd]);
        lo_vel = 0.5 * (ad[o - sd] + ad[o]);
        hi_eps = ep[o];
        lo_eps = ep[o - sd];
        k_hi = 2.0 * hi_eps * mu[o] * inv_rho;  // normal stress 2 mu du_c/dx_c
        k_lo = 2.0 * lo_eps * mu[o - sd] * inv_rho;
      } else {
        hi_vel = 0.5 * (ad[o + sd] + ad[o + sd - sc]);
        lo_vel = 0.5 * (ad[o] + ad[o - sc]);
        hi_eps = 0.25 * (ep[o] + ep[o - sc] + ep[o + sd] + ep[o + sd - sc]);
        lo_eps = 0.25 * (ep[o] + ep[o - sc] + ep[o - sd] + ep[o - sd - sc]);
        k_hi = hi_eps * 0.25 * (mu[o] + mu[o - sc] + mu[o + sd] + mu[o + sd - sc]) * inv_rho;
        k_lo = lo_eps * 0.25 * (mu[o] + mu[o - sc] + mu[o - sd] + mu[o - sd - sc]) * inv_rho;
      }
      // upwind convection and central diffusion: a_P and the two neighbours (<= 0)
      diag += (hi_eps * std::max(hi_vel, 0.0) - lo_eps * std::min(lo_vel, 0.0)) * ih +
              (k_hi + k_lo) * ih * ih;
      const double a_nb[2] = {-lo_eps * std::max(lo_vel, 0.0) * ih - k_lo * ih * ih,
                              hi_eps * std::min(hi_vel, 0.0) * ih - k_hi * ih * ih};
      for (int side = 0; side < 2; ++side) {
        const std::ptrdiff_t nb = o + (side == 0 ? -sd : sd);
        if (id[nb] >= 0) {
          cols[n] = (long long)id[nb];
          vals[n++] = a_nb[side];
          continue;
        }
        // not an unknown: a prescribed boundary face (its change is zero: no term) or a
        // ghost beyond a bounded face, an affine image of this very face (ghost = s q + b):
        // its change folds into the diagonal
        const int g = f[dd] + (side == 0 ? -1 : 1), ncell = f_.s_.cells[dd];
        const bool ghost = !f_.s_.boundaries.periodic(d) &&
                           (d == c ? (g < 0 || g > ncell) : (g < 0 || g >= ncell));
        if (!ghost) continue;
        double sign = 1.0;  // the normal face beyond an outlet plane copies it
        if (d != c) {
          std::array<int, 3> gi = f;
          gi[dd] = g;
          const BoundaryType t =
              velocity_ghost_type(f_.s_.boundaries, d, g < 0 ? 0 : 1, c, gi, f_.s_.cells);
          if (t == BoundaryType::wall || t == BoundaryType::inflow) sign = -1.0;
        }
        diag += sign * a_nb[side];
      }
    }
    diag /= alpha;
    vals[0] = diag;
    // the residual of the discrete momentum equation at the iterate (seed eq. 4, per unit
    // volume and density): R - d(eps u)/dt - eps_f grad p / rho
    r[row] = rd[o] - (e_new * qd[o] - e_old * qn[o]) / dt -
             e_new * (pd[o] - pd[o - sc]) / (h[cc] * f_.s_.density);
    coef[o] = e_new / diag;
    weight[o] = e_new * e_new / diag;
    A.set_row((long long)row, cols, vals, n);
  }
  A.finish();
}

void SimpleScheme::advance(StepReport &rep) {
  const double dt = f_.s_.dt;
  const auto h = f_.s_.spacing;
  const Padded &L = f_.halo_.layout();
  const IndexBox &own = L.owned;
  PhaseClock clock;
  std::array<Field *, 3> vel{&f_.u_, &f_.v_, &f_.w_};
  std::array<Field *, 3> prev{&f_.u_prev_, &f_.v_prev_, &f_.w_prev_};
  for (int c = 0; c < 3; ++c) *prev[std::size_t(c)] = *vel[std::size_t(c)];  // u^n
  const double hmin =
      std::min({f_.s_.cells[0] > 1 ? h[0] : HUGE_VAL, f_.s_.cells[1] > 1 ? h[1] : HUGE_VAL,
                f_.s_.cells[2] > 1 ? h[2] : HUGE_VAL});
  std::vector<double> r, x;
  for (int k = 0; k < f_.s_.simple_max_iterations; ++k) {
    // momentum predictor: A_c (u_c - u_c^k) = r_c(u^k) for each component in turn
    f_.momentum_rhs(f_.ru_, f_.rv_, f_.rw_, f_.eps_);
    double change = 0, umax = 0;
    int its = 0;
    for (int c = 0; c < 3; ++c) {
      const std::size_t cc = std::size_t(c);
      assemble_momentum(c, r);
      x.assign(r.size(), 0.0);
      const SolveReport sr = momentum_[cc]->solve(r, x);
      its = std::max(its, sr.iterations);
      Field &q = *vel[cc];
      for (std::size_t row = 0; row < x.size(); ++row) {
        const auto &f = face_rows_[cc][row];
        double &value = q(f[0], f[1], f[2]);
        value += x[row];
        change = std::max(change, std::fabs(x[row]));
        umax = std::max(umax, std::fabs(value));
      }
    }
    clock.lap(f_.times_.momentum);
    // the off-rank diagonals: the correction coefficients of the faces on a neighbour's side
    f_.halo_.exchange({&f_.u_, &f_.v_, &f_.w_, &face_weight_[0], &face_weight_[1], &face_weight_[2],
                       &face_coef_[0], &face_coef_[1], &face_coef_[2]});
    f_.fill_velocity_ghosts();
    clock.lap(f_.times_.halo);

    // pressure correction: div(eps_f (eps_f / a_P) grad phi) = d eps/dt + div(eps_f u*),
    // u = u* - (eps_f / a_P) grad phi, p += alpha_p rho phi
    double mass = 0;
    coupler::for_each_cell(own, [&](int i, int j, int kk) {
      f_.rhs_(i, j, kk) = f_.mass_residual(i, j, kk);
      mass = std::max(mass, std::fabs(f_.rhs_(i, j, kk)));
    });
    clock.lap(f_.times_.pressure);
    f_.pressure_->set_face_weights({&face_weight_[0], &face_weight_[1], &face_weight_[2]});
    clock.lap(f_.times_.operator_refresh);
    f_.phi_.fill(0.0);
    f_.solve_pressure(rep);
    clock.lap(f_.times_.pressure);
    for (int c = 0; c < 3; ++c) {
      const std::size_t cc = std::size_t(c);
      const std::ptrdiff_t sc = L.stride(c);
      double *q = vel[cc]->data();
      const double *coef = face_coef_[cc].data(), *ph = f_.phi_.data();
      for (const auto &f : face_rows_[cc]) {
        const std::ptrdiff_t o = std::ptrdiff_t(L.index(f[0], f[1], f[2]));
        q[o] -= coef[o] * (ph[o] - ph[o - sc]) / h[cc];
      }
    }
    coupler::for_each_cell(own, [&](int i, int j, int kk) {
      f_.p_(i, j, kk) += f_.s_.relax_pressure * f_.s_.density * f_.phi_(i, j, kk);
    });
    f_.refresh();
    clock.lap(f_.times_.correction);

    double local[3] = {change, umax, mass}, global[3] = {0, 0, 0};
    MPI_Allreduce(local, global, 3, MPI_DOUBLE, MPI_MAX, f_.comm_);
    const double scale = std::max(global[1], 1e-300);
    rep.outer_iterations = k + 1;
    rep.momentum_iterations = its;
    rep.outer_change = global[0] / scale;
    rep.outer_mass_residual = global[2] * hmin / scale;
    if (!std::isfinite(rep.outer_change) || !std::isfinite(rep.outer_mass_residual)) break;
    if (rep.outer_change < f_.s_.simple_tolerance &&
        rep.outer_mass_residual < f_.s_.simple_tolerance)
      break;
  }
  double change = 0;
  for (int c = 0; c < 3; ++c) {
    const std::size_t cc = std::size_t(c);
    for (const auto &f : face_rows_[cc])
      change = std::max(
          change, std::fabs((*vel[cc])(f[0], f[1], f[2]) - (*prev[cc])(f[0], f[1], f[2])) / dt);
  }
  rep.change = change;
  clock.lap(f_.times_.correction);
}

}  // namespace bubbly::flow
