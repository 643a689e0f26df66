// The liquid side of the coupling: see coupling_fields.h.
#include "coupling/coupling_fields.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "bubbly/coupler/contract.h"

namespace bubbly::flow {

CouplingFields::CouplingFields(MPI_Comm comm, const Case &c, const IndexBox &own)
    : comm_(comm), c_(c), own_(own) {
  volume_component_ = coupler::contract::component_offset(c.coupling.fields_in,
                                                         coupler::contract::kBubbleVolume);
  force_component_ = coupler::contract::component_offset(c.coupling.fields_in,
                                                        coupler::contract::kLiquidForce);
}

void CouplingFields::fill(FlowSolver &s, coupler::CellArray &out) {
  const auto &h = c_.grid.spacing;
  const auto &n = c_.grid.cells;
  const double dt = c_.dt;
  // The cell-centred velocity (faces i and i + 1) once, over the owned cells and the one layer
  // around them that the central differences read (the halo across rank and periodic
  // boundaries; not beyond a wall, where the differences are one-sided). Every derivative
  // below is then a difference of two of these values, as the formulas were before.
  IndexBox pad = own_;
  for (int d = 0; d < 3; ++d) {
    if (n[std::size_t(d)] == 1) continue;
    const bool per = c_.boundaries.periodic(d);
    pad.lo[d] = per ? own_.lo[d] - 1 : std::max(own_.lo[d] - 1, 0);
    pad.hi[d] = per ? own_.hi[d] + 1 : std::min(own_.hi[d] + 1, n[std::size_t(d)]);
  }
  const std::size_t padded = std::size_t(pad.cells());
  const std::array<std::ptrdiff_t, 3> ps{1, pad.extent(0), std::ptrdiff_t(pad.extent(0)) * pad.extent(1)};
  centre_.resize(3 * padded);
  {
    std::array<Field *, 3> face{&s.u(), &s.v(), &s.w()};
    for (int c = 0; c < 3; ++c) {
      Field &f = *face[std::size_t(c)];
      double *uc = &centre_[std::size_t(c) * padded];
      std::size_t q = 0;
      coupler::for_each_cell(pad, [&](int i, int j, int k) {
        uc[q++] = 0.5 * (f(i, j, k) + f(i + (c == 0), j + (c == 1), k + (c == 2)));
      });
    }
  }
  // d/dx_d at a cell of coordinate m along d: central inside and across periodic boundaries,
  // one-sided in the first and last cell next to a wall, zero on a single-cell axis; as
  // (q[o + up] - q[o - down]) / den, the arithmetic of each case (zero: (q - q) / 1)
  struct Stencil {
    std::ptrdiff_t up = 0, down = 0;
    double den = 1.0;
  };
  const std::array<bool, 3> per{c_.boundaries.periodic(0), c_.boundaries.periodic(1),
                                c_.boundaries.periodic(2)};
  auto stencil = [&](int d, int m, std::ptrdiff_t sd) {
    const std::size_t a = std::size_t(d);
    Stencil st;
    if (n[a] == 1) return st;
    if (!per[a] && m == 0) {
      st.up = sd;
      st.den = h[a];
    } else if (!per[a] && m == n[a] - 1) {
      st.down = sd;
      st.den = h[a];
    } else {
      st.up = st.down = sd;
      st.den = 2.0 * h[a];
    }
    return st;
  };
  auto diff = [](const double *q, std::ptrdiff_t o, const Stencil &st) {
    return (q[o + st.up] - q[o - st.down]) / st.den;
  };
  const std::size_t cells = std::size_t(own_.cells());
  if (out.box != own_) throw std::logic_error("CouplingFields::fill: fields not on the owned box");
  if (previous_velocity_.size() != 3 * cells) previous_velocity_.assign(3 * cells, 0.0);
  const bool first = !have_previous_;
  // where each field's components start in `out` (-1: not sent)
  int at_u = -1, at_grad_p = -1, at_dudt = -1, at_vorticity = -1, at_eps = -1, at_p = -1;
  {
    int offset = 0;
    for (const auto &f : c_.coupling.fields_out) {
      int *at = f.name == "u"           ? &at_u
                : f.name == "grad_p"    ? &at_grad_p
                : f.name == "DuDt"      ? &at_dudt
                : f.name == "vorticity" ? &at_vorticity
                : f.name == "eps_l"     ? &at_eps
                : f.name == "p"         ? &at_p
                                        : nullptr;
      if (at) *at = offset;
      offset += f.components;
    }
  }
  auto column = [&](int at, int c) { return out.data.data() + std::size_t(at + c) * cells; };
  const double *uc[3] = {&centre_[0], &centre_[padded], &centre_[2 * padded]};
  const Field &p = s.p();
  const Field &eps = s.eps();
  const Padded &pl = p.layout();
  const std::array<std::ptrdiff_t, 3> fs{1, pl.stride(1), pl.stride(2)};
  // the x stencils of the row (they depend on i only), for the padded velocity and for p
  const int nx = own_.extent(0);
  std::vector<Stencil> sx(static_cast<std::size_t>(nx)), px(sx.size());
  for (int i = 0; i < nx; ++i) {
    sx[std::size_t(i)] = stencil(0, own_.lo[0] + i, ps[0]);
    px[std::size_t(i)] = stencil(0, own_.lo[0] + i, fs[0]);
  }
  double *prev = previous_velocity_.data();
  std::size_t q = 0;
  coupler::for_each_row(own_, [&](int j, int k) {
    const Stencil sy = stencil(1, j, ps[1]), sz = stencil(2, k, ps[2]);
    const Stencil py = stencil(1, j, fs[1]), pz = stencil(2, k, fs[2]);
    const std::ptrdiff_t o0 = std::ptrdiff_t(own_.lo[0] - pad.lo[0]) + ps[1] * (j - pad.lo[1]) +
                              ps[2] * (k - pad.lo[2]);
    const std::ptrdiff_t f0 = std::ptrdiff_t(pl.index(own_.lo[0], j, k));
    for (int i = 0; i < nx; ++i, ++q) {
      const std::ptrdiff_t o = o0 + i, fo = f0 + i;
      const Stencil *st[3] = {&sx[std::size_t(i)], &sy, &sz};
      const double now[3] = {uc[0][o], uc[1][o], uc[2][o]};
      if (at_u >= 0)
        for (int c = 0; c < 3; ++c) column(at_u, c)[q] = now[c];
      if (at_grad_p >= 0) {
        const Stencil *pt[3] = {&px[std::size_t(i)], &py, &pz};
        for (int d = 0; d < 3; ++d) column(at_grad_p, d)[q] = diff(p.data(), fo, *pt[d]);
      }
      if (at_dudt >= 0) {
        // du/dt + (u . grad) u at the cell centre
        for (int c = 0; c < 3; ++c) {
          double adv = 0;
          for (int d = 0; d < 3; ++d) adv += now[d] * diff(uc[c], o, *st[d]);
          const double before = first ? now[c] : prev[3 * q + std::size_t(c)];
          column(at_dudt, c)[q] = (now[c] - before) / dt + adv;
        }
      }
      if (at_vorticity >= 0) {
        column(at_vorticity, 0)[q] = diff(uc[2], o, sy) - diff(uc[1], o, sz);
        column(at_vorticity, 1)[q] = diff(uc[0], o, sz) - diff(uc[2], o, sx[std::size_t(i)]);
        column(at_vorticity, 2)[q] = diff(uc[1], o, sx[std::size_t(i)]) - diff(uc[0], o, sy);
      }
      if (at_eps >= 0) column(at_eps, 0)[q] = eps.data()[fo];
      if (at_p >= 0) column(at_p, 0)[q] = p.data()[fo];
      for (int c = 0; c < 3; ++c) prev[3 * q + std::size_t(c)] = now[c];
    }
  });
  have_previous_ = true;
}

std::vector<std::vector<double>> CouplingFields::state() const {
  const std::size_t cells = std::size_t(own_.cells());
  std::vector<std::vector<double>> out(3, std::vector<double>(cells, 0.0));
  if (previous_velocity_.size() == 3 * cells)
    for (std::size_t q = 0; q < cells; ++q)
      for (std::size_t c = 0; c < 3; ++c) out[c][q] = previous_velocity_[3 * q + c];
  return out;
}

void CouplingFields::restore(const std::vector<std::vector<double>> &values) {
  const std::size_t cells = std::size_t(own_.cells());
  previous_velocity_.assign(3 * cells, 0.0);
  for (std::size_t q = 0; q < cells; ++q)
    for (std::size_t c = 0; c < 3; ++c) previous_velocity_[3 * q + c] = values[c][q];
  have_previous_ = true;
}

namespace {
// 1 - pi / (3 sqrt 2): the liquid left by the densest packing of equal spheres
constexpr double kMinLiquid = 1.0 - 0.74048048969306104;
}  // namespace

DepositReport CouplingFields::apply(const coupler::FixedArray &deposits, FlowSolver &s) {
  const auto &h = c_.grid.spacing;
  const double volume = h[0] * h[1] * h[2];
  const double floor = c_.coupling.min_liquid_fraction;
  DepositReport rep;
  std::array<std::vector<double>, 3> force;
  for (auto &f : force) f.reserve(std::size_t(own_.cells()));
  double local[6] = {0, 0, 0, 0, 0, 0};  // gas volume, force x y z, guarded cells, guarded volume
  coupler::for_each_cell(own_, [&](int i, int j, int k) {
    const double gas = coupler::from_fixed(deposits.at(volume_component_, i, j, k));
    local[0] += gas;
    rep.max_gas_fraction = std::max(rep.max_gas_fraction, gas / volume);
    double eps = 1.0 - gas / volume;
    if (!(eps > kMinLiquid) && floor <= 0) {
      // more gas than spheres can pack (Kepler's 0.7405): the liquid equations would divide
      // by a vanishing liquid fraction, and the collision step should never let it come to that
      char m[360];
      std::snprintf(m, sizeof m,
                    "the bubbles' gas fills %.4g of cell (%d, %d, %d), more than the densest "
                    "packing of spheres (%.4g): over-packed beyond what the collision step "
                    "prevents; a wider filter ([coupling] halo and the LAMMPS filter) spreads it",
                    gas / volume, i, j, k, 1.0 - kMinLiquid);
      throw std::runtime_error(m);
    }
    if (eps < floor) {
      // seed §3.2 b: over-packed cells would make the pressure equation singular
      local[4] += 1;
      local[5] += (floor - eps) * volume;
      eps = floor;
    }
    s.eps()(i, j, k) = eps;
    for (int c = 0; c < 3; ++c) {
      const double f = coupler::from_fixed(deposits.at(force_component_ + c, i, j, k));
      local[1 + c] += f;
      force[std::size_t(c)].push_back(f / volume);
    }
  });
  double all[6];
  MPI_Allreduce(local, all, 6, MPI_DOUBLE, MPI_SUM, comm_);
  MPI_Allreduce(MPI_IN_PLACE, &rep.max_gas_fraction, 1, MPI_DOUBLE, MPI_MAX, comm_);
  rep.gas_volume = all[0];
  for (int c = 0; c < 3; ++c) rep.force[c] = all[1 + c];
  rep.guarded_cells = long(all[4]);
  rep.guarded_volume = all[5];
  s.set_cell_forces(force);
  return rep;
}

}  // namespace bubbly::flow
