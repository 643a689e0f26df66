// The liquid's state and the operators both time schemes share (flow_solver.h): the
// momentum right-hand side (the convection of stencils.h, central stresses), continuity,
// boundary fluxes, measurements, and the step that wraps the scheme picked at construction.
#include "solver/flow_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "grid/stencils.h"
#include "solver/scheme.h"

namespace bubbly::flow {

FlowSolver::FlowSolver(MPI_Comm comm, const std::vector<IndexBox> &boxes, const FlowSettings &s)
    : comm_(comm),
      s_(s),
      halo_(comm, boxes, s.cells, s.boundaries.periodic_axes(), kHalo,
            {!s.boundaries.periodic(0) && s.boundaries.has_outlet(0, 1),
             !s.boundaries.periodic(1) && s.boundaries.has_outlet(1, 1),
             !s.boundaries.periodic(2) && s.boundaries.has_outlet(2, 1)}) {
  const Padded &l = halo_.layout();
  for (Field *f :
       {&u_, &v_, &w_, &p_, &phi_, &rhs_, &ru_, &rv_, &rw_, &ru_old_, &rv_old_, &rw_old_})
    *f = Field(l);
  eps_ = Field(l, 1.0);
  eps_old_ = Field(l, 1.0);
  eps_older_ = Field(l, 1.0);
  mu_eff_ = Field(l, s.viscosity);
  for (auto &f : force_) f = Field(l, 0.0);
  for (Field *f : {&u_prev_, &v_prev_, &w_prev_}) *f = Field(l, 0.0);
  div_ = Field(l, 0.0);
  for (Field *f : {&flux_conv_, &flux_stress_, &diff_sum_}) *f = Field(l, 0.0);
  for (auto &f : outlet_state_) f = Field(l, 0.0);
  if (s.implicit_gas_flux)
    for (int c = 0; c < 3; ++c) {
      const std::size_t cc = std::size_t(c);
      inner_face_[cc] = Field(l, 0.0);
      flux_weight_[cc] = Field(l, 1.0);
      coupler::for_each_cell(l.box, [&](int i, int j, int k) {
        const int idx = std::array<int, 3>{i, j, k}[cc];
        if (s.boundaries.periodic(c) || (idx > 0 && idx < s.cells[cc])) inner_face_[cc](i, j, k) = 1;
      });
    }
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const BoundaryType t = s.boundaries.face[std::size_t(d)][std::size_t(side)].type;
      open_ = open_ || t == BoundaryType::inflow || s.boundaries.has_outlet(d, side);
    }
  for (int c = 0; c < 3; ++c)
    velocity_ghosts_[std::size_t(c)] = GhostPlan::velocity(l, c, s.boundaries, s.cells);
  pressure_ghosts_ = GhostPlan::scalar(l, s.boundaries, s.cells, AtOutlet::pressure);
  eps_ghosts_ = GhostPlan::scalar(l, s.boundaries, s.cells, AtOutlet::zero_gradient);
  phi_ghosts_ = GhostPlan::scalar(l, s.boundaries, s.cells, AtOutlet::zero);
  pressure_ = std::make_unique<PressureSolver>(comm, halo_, s.boundaries, s.cells, s.spacing, boxes,
                                               s.pressure_tolerance, s.pressure_max_iterations,
                                               s.pressure_preconditioner, s.pressure_solver);
  scheme_ = s.scheme == "simple" ? make_simple_scheme(*this) : make_projection_scheme(*this);
}

FlowSolver::~FlowSolver() = default;

std::vector<std::pair<std::string, Field *>> FlowSolver::state() {
  std::vector<std::pair<std::string, Field *>> st{{"eps_l", &eps_},     {"eps_l_old", &eps_old_},
                                                  {"u_face", &u_},      {"v_face", &v_},
                                                  {"w_face", &w_},      {"p", &p_},
                                                  {"phi", &phi_},       {"ru_old", &ru_old_},
                                                  {"rv_old", &rv_old_}, {"rw_old", &rw_old_}};
  // a coupled run's state between steps also holds the bubbles' last deposits: the next
  // liquid fraction (eps_l, then eps_l_old and eps_l_older for BDF2) and the source Phi
  st.emplace_back("eps_l_older", &eps_older_);
  st.emplace_back("force_x", &force_[0]);
  st.emplace_back("force_y", &force_[1]);
  st.emplace_back("force_z", &force_[2]);
  if (outlet_high(0) || outlet_high(1) || outlet_high(2)) {
    move_outlet_faces(/*pack=*/true);
    const char *names[6] = {"u_outlet",      "v_outlet",      "w_outlet",
                            "ru_old_outlet", "rv_old_outlet", "rw_old_outlet"};
    for (std::size_t n = 0; n < 6; ++n) st.emplace_back(names[n], &outlet_state_[n]);
  }
  return st;
}

void FlowSolver::move_outlet_faces(bool pack) {
  std::array<Field *, 6> live{&u_, &v_, &w_, &ru_old_, &rv_old_, &rw_old_};
  const IndexBox &own = halo_.layout().owned;
  for (int c = 0; c < 3; ++c) {
    if (!outlet_high(c) || own.hi[c] != s_.cells[std::size_t(c)]) continue;
    IndexBox last = own;  // the owned cells next to the high boundary of axis c
    last.lo[c] = own.hi[c] - 1;
    const int di = c == 0, dj = c == 1, dk = c == 2;
    for (std::size_t f : {std::size_t(c), std::size_t(c) + 3})
      coupler::for_each_cell(last, [&](int i, int j, int k) {
        double &face = (*live[f])(i + di, j + dj, k + dk);
        double &store = outlet_state_[f](i, j, k);
        if (pack)
          store = face;
        else
          face = store;
      });
  }
}

void FlowSolver::refresh() {
  halo_.exchange({&u_, &v_, &w_, &p_});
  fill_velocity_ghosts();
  pressure_ghosts_.apply(p_);
}

double FlowSolver::mass_residual(int i, int j, int k) const {
  // d eps/dt + div(eps_f u) at the new level: the discrete liquid continuity of seed eq. 3,
  // with d eps/dt by BDF2 (3 eps^{n+1} - 4 eps^n + eps^{n-1}) / (2 dt) once a history exists
  // (second order in time; it still conserves the total liquid volume exactly), backward
  // Euler on the first step
  const auto h = s_.spacing;
  auto ef = [&](int a, int b, int c, int di, int dj, int dk) {
    return 0.5 * (eps_(a, b, c) + eps_(a - di, b - dj, c - dk));
  };
  const double deps_dt =
      bdf2_ ? (3.0 * eps_(i, j, k) - 4.0 * eps_old_(i, j, k) + eps_older_(i, j, k)) / (2.0 * s_.dt)
            : (eps_(i, j, k) - eps_old_(i, j, k)) / s_.dt;
  return deps_dt +
         (ef(i + 1, j, k, 1, 0, 0) * u_(i + 1, j, k) - ef(i, j, k, 1, 0, 0) * u_(i, j, k)) / h[0] +
         (ef(i, j + 1, k, 0, 1, 0) * v_(i, j + 1, k) - ef(i, j, k, 0, 1, 0) * v_(i, j, k)) / h[1] +
         (ef(i, j, k + 1, 0, 0, 1) * w_(i, j, k + 1) - ef(i, j, k, 0, 0, 1) * w_(i, j, k)) / h[2];
}

double FlowSolver::mass_residual_at(std::ptrdiff_t o) const {
  // mass_residual(i, j, k) term by term (bitwise the same), by offsets
  const auto h = s_.spacing;
  const Padded &L = halo_.layout();
  const std::ptrdiff_t sy = L.stride(1), sz = L.stride(2);
  const double *e = eps_.data(), *u = u_.data(), *v = v_.data(), *w = w_.data();
  auto ef = [&](std::ptrdiff_t q, std::ptrdiff_t s) { return 0.5 * (e[q] + e[q - s]); };
  const double deps_dt =
      bdf2_ ? (3.0 * e[o] - 4.0 * eps_old_.data()[o] + eps_older_.data()[o]) / (2.0 * s_.dt)
            : (e[o] - eps_old_.data()[o]) / s_.dt;
  double r = deps_dt + (ef(o + 1, 1) * u[o + 1] - ef(o, 1) * u[o]) / h[0] +
             (ef(o + sy, sy) * v[o + sy] - ef(o, sy) * v[o]) / h[1] +
             (ef(o + sz, sz) * w[o + sz] - ef(o, sz) * w[o]) / h[2];
  if (s_.implicit_gas_flux) {
    // the gas's share of the velocity change since u^n, on inner faces (FlowSettings)
    const double *up = u_prev_.data(), *vp = v_prev_.data(), *wp = w_prev_.data();
    auto g = [&](int c, const double *q, const double *qp, std::ptrdiff_t f, std::ptrdiff_t s) {
      return inner_face_[std::size_t(c)].data()[f] * (1.0 - ef(f, s)) * (q[f] - qp[f]);
    };
    r += gas_flux_share() * ((g(0, u, up, o + 1, 1) - g(0, u, up, o, 1)) / h[0] +
                             (g(1, v, vp, o + sy, sy) - g(1, v, vp, o, sy)) / h[1] +
                             (g(2, w, wp, o + sz, sz) - g(2, w, wp, o, sz)) / h[2]);
  }
  return r;
}

void FlowSolver::set_gas_flux_weights() {
  const Padded &L = halo_.layout();
  const double b = gas_flux_share();
  const double *e = eps_.data();
  for (int c = 0; c < 3; ++c) {
    const std::size_t cc = std::size_t(c);
    const std::ptrdiff_t sc = L.stride(c);
    const double *m = inner_face_[cc].data();
    double *wf = flux_weight_[cc].data();
    for (std::ptrdiff_t o = sc; o < std::ptrdiff_t(L.size()); ++o) {
      const double ef = 0.5 * (e[o] + e[o - sc]);
      wf[o] = 1.0 + b * m[o] * (1.0 - ef) / ef;
    }
  }
  flux_weight_share_ = b;
}

const std::vector<std::ptrdiff_t> &FlowSolver::unknown_faces(int comp) {
  if (!unknown_faces_built_) {
    const Padded &L = halo_.layout();
    for (int c = 0; c < 3; ++c)
      coupler::for_each_cell(face_box(c), [&](int i, int j, int k) {
        if (unknown_face(c, i, j, k))
          unknown_faces_[std::size_t(c)].push_back(std::ptrdiff_t(L.index(i, j, k)));
      });
    unknown_faces_built_ = true;
  }
  return unknown_faces_[std::size_t(comp)];
}

bool FlowSolver::unknown_face(int comp, int i, int j, int k) const {
  // owned faces are the low faces of owned cells; the face at index 0 of a bounded axis is on
  // the boundary, prescribed unless it is an outlet; the high boundary face (index n) is an
  // unknown of the owner of the cell below it where it is an outlet, nobody's elsewhere
  const std::array<int, 3> c{i, j, k};
  const int idx = c[std::size_t(comp)];
  const int n = s_.cells[std::size_t(comp)];
  if (s_.boundaries.periodic(comp) || (idx > 0 && idx < n)) return true;
  const std::size_t ta = comp == 0 ? 1 : 0, tb = comp == 2 ? 1 : 2;
  return s_.boundaries.at(comp, idx == 0 ? 0 : 1, c[ta], c[tb]).type == BoundaryType::outlet;
}

IndexBox FlowSolver::face_box(int comp) const {
  IndexBox faces = halo_.layout().owned;
  const std::size_t c = std::size_t(comp);
  if (s_.boundaries.periodic(comp)) return faces;
  if (!s_.boundaries.has_outlet(comp, 0)) faces.lo[c] = std::max(faces.lo[c], 1);
  if (outlet_high(comp) && faces.hi[c] == s_.cells[c]) faces.hi[c] += 1;
  return faces;
}

void FlowSolver::boundary_fluxes(StepReport &rep) const {
  // eps_f u . n over the boundary faces, with eps_f as in mass_residual (the ghost eps is the
  // cell's own), so that the fluxes balance the discrete continuity exactly
  const IndexBox &own = halo_.layout().owned;
  const std::array<const Field *, 3> vel{&u_, &v_, &w_};
  const auto h = s_.spacing;
  std::array<double, 6> local{};
  for (int d = 0; d < 3; ++d) {
    if (s_.boundaries.periodic(d)) continue;
    const int n = s_.cells[std::size_t(d)];
    const double area = h[0] * h[1] * h[2] / h[std::size_t(d)];
    const int di = d == 0, dj = d == 1, dk = d == 2;
    for (int side = 0; side < 2; ++side) {
      const int plane = side == 0 ? 0 : n;
      if (side == 0 ? own.lo[d] != 0 : own.hi[d] != n) continue;
      IndexBox faces = own;
      faces.lo[d] = plane;
      faces.hi[d] = plane + 1;
      double sum = 0;
      coupler::for_each_cell(faces, [&](int i, int j, int k) {
        const double ef = 0.5 * (eps_(i, j, k) + eps_(i - di, j - dj, k - dk));
        sum += ef * (*vel[std::size_t(d)])(i, j, k);
      });
      local[std::size_t(2 * d + side)] = (side == 0 ? -sum : sum) * area;
    }
  }
  MPI_Allreduce(local.data(), rep.outflow.data(), 6, MPI_DOUBLE, MPI_SUM, comm_);
}

void FlowSolver::viscosity_and_divergence() {
  // effective viscosity mu + mu_T (Vreman, seed eq. 7) and div(u) at every cell of the padded
  // box whose stencil is available; the momentum stencil reads them one cell into the halo
  const auto h = s_.spacing;
  const Padded &L = halo_.layout();
  IndexBox inner = L.box;
  for (int d = 0; d < 3; ++d) {
    inner.lo[d] += 1;
    inner.hi[d] -= 1;
  }
  const double delta[3] = {h[0], h[1], h[2]};
  if (!s_.vreman) {  // laminar: mu_eff stays mu; only the divergence is needed
    const std::ptrdiff_t sy = L.stride(1), sz = L.stride(2);
    const double *u = u_.data(), *v = v_.data(), *w = w_.data();
    double *dv = div_.data();
    const double ix = 1 / h[0], iy = 1 / h[1], iz = 1 / h[2];
    coupler::for_each_row(inner, [&](int j, int k) {
      const std::ptrdiff_t o0 = std::ptrdiff_t(L.index(inner.lo[0], j, k));
      for (std::ptrdiff_t o = o0; o < o0 + inner.extent(0); ++o)
        dv[o] = (u[o + 1] - u[o]) * ix + (v[o + sy] - v[o]) * iy + (w[o + sz] - w[o]) * iz;
    });
    return;
  }
  // alpha[a][b] = d u_b / d x_a at the cell centre: the normal derivatives across the cell,
  // the others by central differences along a at the two b-faces of the cell, averaged
  const std::array<std::ptrdiff_t, 3> st{1, L.stride(1), L.stride(2)};
  const std::array<const double *, 3> ud{u_.data(), v_.data(), w_.data()};
  std::array<double, 3> inv_h{}, quarter_inv_h{};
  for (std::size_t a = 0; a < 3; ++a) {
    const bool flat = s_.cells[a] == 1;  // nothing varies along a
    inv_h[a] = flat ? 0.0 : 1.0 / h[a];
    quarter_inv_h[a] = 0.25 * inv_h[a];
  }
  double *mu = mu_eff_.data(), *dv = div_.data();
  coupler::for_each_row(inner, [&](int j, int k) {
    const std::ptrdiff_t o0 = std::ptrdiff_t(L.index(inner.lo[0], j, k));
    for (std::ptrdiff_t o = o0; o < o0 + inner.extent(0); ++o) {
      double alpha[3][3];
      for (std::size_t a = 0; a < 3; ++a) {
        const std::ptrdiff_t sa = st[a];
        for (std::size_t b = 0; b < 3; ++b) {
          const double *q = ud[b];
          if (a == b) {
            alpha[a][b] = (q[o + sa] - q[o]) * inv_h[a];
          } else {
            const std::ptrdiff_t sb = st[b];
            alpha[a][b] =
                (q[o + sa] - q[o - sa] + q[o + sa + sb] - q[o - sa + sb]) * quarter_inv_h[a];
          }
        }
      }
      dv[o] = alpha[0][0] + alpha[1][1] + alpha[2][2];
      mu[o] = s_.viscosity + stencil::vreman_viscosity(alpha, delta, s_.density, s_.vreman_cs);
    }
  });
}

void FlowSolver::momentum_rhs(Field &ru, Field &rv, Field &rw, const Field &eps_level) {
  // R = [-div(rho eps u u) - div(eps tau) ]/rho + eps_f g per face, the rate of change of
  // eps u (seed eq. 4 without the pressure, which the projection adds), with the viscous
  // stress of eq. 5: tau = -mu_eff (grad u + grad u^T - 2/3 I div u), mu_eff = mu + mu_T.
  viscosity_and_divergence();
  const double inv_rho = 1.0 / s_.density;
  const double *mu = mu_eff_.data();
  const double *dv = div_.data();
  const auto h = s_.spacing;
  const Padded &L = halo_.layout();
  std::array<Field *, 3> vel{&u_, &v_, &w_};
  std::array<Field *, 3> out{&ru, &rv, &rw};
  const double *ep = eps_level.data();  // projection: the level of u^n, R^n = R(u^n, eps^n)
  const std::array<std::ptrdiff_t, 3> st{L.stride(0), L.stride(1), L.stride(2)};
  std::array<double, 3> inv_h{1 / h[0], 1 / h[1], 1 / h[2]};
  // the loops below once per convection scheme, the face value inlined in each. Each flux is
  // computed once, at the low flux face of every face's control volume (and one beyond the
  // last along d), and differenced after: the high face of one control volume is the low face
  // of the next, so the fluxes telescope exactly (momentum is conserved to round-off) and cost
  // half of evaluating both sides
  double *Fc = flux_conv_.data(), *Fs = flux_stress_.data(), *ds = diff_sum_.data();
  auto faces_with = [&](auto face_value) {
    for (int c = 0; c < 3; ++c) {
      const double *qd = vel[std::size_t(c)]->data();
      double *rd = out[std::size_t(c)]->data();
      const double *fd = force_[std::size_t(c)].data();
      const double gc = s_.gravity[std::size_t(c)];
      const std::ptrdiff_t sc = st[std::size_t(c)];
      // the unknown faces (and where an outlet is only a patch, its wall neighbours, unused)
      const IndexBox faces = face_box(c);
      coupler::for_each_row(faces, [&](int j, int k) {
        const std::ptrdiff_t row = std::ptrdiff_t(L.index(faces.lo[0], j, k));
        for (std::ptrdiff_t o = row; o < row + faces.extent(0); ++o) rd[o] = ds[o] = 0.0;
      });
      for (int d = 0; d < 3; ++d) {
        if (s_.cells[std::size_t(d)] == 1) continue;  // a 2D case: nothing varies along d
        const std::ptrdiff_t sd = st[std::size_t(d)];
        const double *ad = vel[std::size_t(d)]->data();  // the transporting component
        const double ihd = inv_h[std::size_t(d)];
        const double ihc = inv_h[std::size_t(c)];
        // transport velocity, liquid fraction and stress at the low flux face of the control
        // volume of face o: a cell centre along c, a cell edge across it (averages of the cells
        // below the edge first, so that both control volumes beside it see the same bits)
        IndexBox ext = faces;
        ext.hi[std::size_t(d)] += 1;
        coupler::for_each_row(ext, [&](int j, int k) {
          const std::ptrdiff_t row = std::ptrdiff_t(L.index(ext.lo[0], j, k));
          for (std::ptrdiff_t o = row; o < row + ext.extent(0); ++o) {
            double lo_vel, lo_eps, lo_stress;
            if (d == c) {
              lo_vel = 0.5 * (ad[o - sd] + ad[o]);
              lo_eps = ep[o - sd];
              lo_stress =
                  lo_eps * mu[o - sd] * (2.0 * (qd[o] - qd[o - sd]) * ihd - 2.0 / 3.0 * dv[o - sd]);
            } else {
              lo_vel = 0.5 * (ad[o] + ad[o - sc]);
              lo_eps = 0.25 * (ep[o - sd] + ep[o - sd - sc] + ep[o] + ep[o - sc]);
              const double lo_mu = 0.25 * (mu[o - sd] + mu[o - sd - sc] + mu[o] + mu[o - sc]);
              lo_stress =
                  lo_eps * lo_mu * ((qd[o] - qd[o - sd]) * ihd + (ad[o] - ad[o - sc]) * ihc);
            }
            // the convected value at the face between q[o-sd] and q[o]
            const double q_lo = face_value(lo_vel, qd[o - 2 * sd], qd[o - sd], qd[o], qd[o + sd]);
            Fc[o] = lo_eps * lo_vel * q_lo;
            Fs[o] = lo_stress;
          }
        });
        coupler::for_each_row(faces, [&](int j, int k) {
          const std::ptrdiff_t row = std::ptrdiff_t(L.index(faces.lo[0], j, k));
          for (std::ptrdiff_t o = row; o < row + faces.extent(0); ++o) {
            rd[o] -= (Fc[o + sd] - Fc[o]) * ihd;
            ds[o] += (Fs[o + sd] - Fs[o]) * ihd;
          }
        });
      }
      coupler::for_each_row(faces, [&](int j, int k) {
        const std::ptrdiff_t row = std::ptrdiff_t(L.index(faces.lo[0], j, k));
        for (std::ptrdiff_t o = row; o < row + faces.extent(0); ++o) {
          const double eps_face = 0.5 * (ep[o] + ep[o - sc]);
          rd[o] = rd[o] + inv_rho * (ds[o] + fd[o]) + eps_face * gc;
        }
      });
    }
  };
  switch (s_.convection) {
    case Convection::barton:
      faces_with(stencil::Barton{});
      break;
    case Convection::central:
      faces_with(stencil::Central{});
      break;
    case Convection::quick:
      faces_with(stencil::Quick{});
      break;
  }
}

void FlowSolver::set_cell_forces(const std::array<std::vector<double>, 3> &cell_force) {
  const IndexBox &own = halo_.layout().owned;
  std::array<Field, 3> f{Field(halo_.layout()), Field(halo_.layout()), Field(halo_.layout())};
  for (int c = 0; c < 3; ++c) {
    std::size_t q = 0;
    coupler::for_each_cell(own, [&](int i, int j, int k) {
      f[std::size_t(c)](i, j, k) = cell_force[std::size_t(c)][q++];
    });
  }
  halo_.exchange({&f[0], &f[1], &f[2]});
  for (int c = 0; c < 3; ++c) {
    const int n = s_.cells[std::size_t(c)];
    const bool per = s_.boundaries.periodic(c);
    Field &F = f[std::size_t(c)];
    Field &out = force_[std::size_t(c)];
    out.fill(0.0);
    const int di = c == 0, dj = c == 1, dk = c == 2;
    coupler::for_each_cell(face_box(c), [&](int i, int j, int k) {
      if (!unknown_face(c, i, j, k)) return;
      const int m = c == 0 ? i : c == 1 ? j : k;  // face m lies between cells m-1 and m
      if (!per && (m <= 0 || m >= n)) return;     // boundary faces take no share
      // share of cell m-1 (its high face) and of cell m (its low face)
      const double below = per || m - 1 > 0 ? 0.5 : 1.0;
      const double above = per || m < n - 1 ? 0.5 : 1.0;
      out(i, j, k) = below * F(i - di, j - dj, k - dk) + above * F(i, j, k);
    });
  }
}

StepReport FlowSolver::step() {
  StepReport rep;
  refresh_liquid_fraction();
  scheme_->advance(rep);
  PhaseClock clock;
  measure(rep);
  clock.lap(times_.correction);
  if (open_) boundary_fluxes(rep);
  // the new level becomes the old one; the caller sets the next into eps() before the next step
  std::swap(eps_older_, eps_old_);  // one field copy per step, not two
  eps_old_ = eps_;
  bdf2_ = true;
  time_ += s_.dt;
  ++steps_;
  return rep;
}

void FlowSolver::measure(StepReport &rep) {
  const IndexBox &own = halo_.layout().owned;
  const auto h = s_.spacing;
  const double dt = s_.dt;
  double div = 0, cfl = 0;
  std::array<int, 3> at = own.lo;
  const Padded &L = halo_.layout();
  const double *u = u_.data(), *v = v_.data(), *w = w_.data();
  coupler::for_each_row(own, [&](int j, int k) {
    const std::ptrdiff_t row = std::ptrdiff_t(L.index(own.lo[0], j, k)) - own.lo[0];
    for (int i = own.lo[0]; i < own.hi[0]; ++i) {
      const std::ptrdiff_t o = row + i;
      div = std::max(div, std::fabs(mass_residual_at(o)));
      double c = std::max(
          {std::fabs(u[o]) * dt / h[0], std::fabs(v[o]) * dt / h[1], std::fabs(w[o]) * dt / h[2]});
      if (!std::isfinite(c)) c = HUGE_VAL;  // NaN or inf: the worst possible
      if (c > cfl || (c == HUGE_VAL && cfl < HUGE_VAL)) {
        cfl = c;
        at = {i, j, k};
      }
    }
  });
  if (!std::isfinite(div)) div = HUGE_VAL;
  double local[2] = {div, rep.change}, global[2] = {0, 0};
  MPI_Allreduce(local, global, 2, MPI_DOUBLE, MPI_MAX, comm_);
  struct {
    double value;
    int rank;
  } mine{cfl, 0}, worst{0, 0};
  MPI_Comm_rank(comm_, &mine.rank);
  MPI_Allreduce(&mine, &worst, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_);
  MPI_Bcast(at.data(), 3, MPI_INT, worst.rank, comm_);
  rep.max_divergence = global[0];
  rep.change = global[1];
  rep.cfl = worst.value;
  rep.cfl_cell = at;
  rep.finite = std::isfinite(worst.value) && std::isfinite(global[0]) && std::isfinite(global[1]);
}

void FlowSolver::solve_pressure(StepReport &rep) {
  const SolveReport sr = pressure_->solve(rhs_, phi_);
  rep.pressure_iterations = sr.iterations;
  rep.pressure_residual = sr.residual;
  halo_.exchange({&phi_});
  phi_ghosts_.apply(phi_);
}

void FlowSolver::refresh_liquid_fraction() {
  // the new level (set by the caller: coupling or case file) and the old one, halos and
  // boundary ghosts filled, before either scheme's step uses them
  halo_.exchange({&eps_, &eps_old_});
  eps_ghosts_.apply(eps_);
  eps_ghosts_.apply(eps_old_);
}

}  // namespace bubbly::flow
