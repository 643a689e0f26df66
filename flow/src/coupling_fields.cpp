// The liquid side of the coupling: see coupling_fields.h.
#include "coupling_fields.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace bubbly::flow {

CouplingFields::CouplingFields(MPI_Comm comm, const Case &c, const IndexBox &own)
    : comm_(comm), c_(c), own_(own) {
  int offset = 0;
  for (const auto &f : c.coupling.fields_in) {
    if (f.name == "bubble_volume" && f.components == 1) volume_component_ = offset;
    if (f.name == "phi" && f.components == 3) force_component_ = offset;
    offset += f.components;
  }
}

void CouplingFields::fill(ProjectionSolver &s, coupler::CellArray &out) {
  const auto &h = c_.grid.spacing;
  const auto &n = c_.grid.cells;
  const double dt = c_.dt;
  // cell-centred velocity at any cell the halo reaches (faces i and i + 1)
  auto U = [&](int comp, int i, int j, int k) {
    Field &f = comp == 0 ? s.u() : comp == 1 ? s.v() : s.w();
    return 0.5 * (f(i, j, k) + f(i + (comp == 0), j + (comp == 1), k + (comp == 2)));
  };
  // d/dx_d of a cell quantity: central inside and across periodic boundaries, one-sided in
  // the first and last cell next to a wall, zero on a single-cell axis
  auto derivative = [&](auto &&q, int d, int i, int j, int k) {
    const int m = d == 0 ? i : d == 1 ? j : k;
    const int di = d == 0, dj = d == 1, dk = d == 2;
    if (n[std::size_t(d)] == 1) return 0.0;
    const bool per = c_.boundaries.periodic(d);
    if (!per && m == 0) return (q(i + di, j + dj, k + dk) - q(i, j, k)) / h[std::size_t(d)];
    if (!per && m == n[std::size_t(d)] - 1)
      return (q(i, j, k) - q(i - di, j - dj, k - dk)) / h[std::size_t(d)];
    return (q(i + di, j + dj, k + dk) - q(i - di, j - dj, k - dk)) / (2.0 * h[std::size_t(d)]);
  };
  const std::size_t cells = std::size_t(own_.cells());
  if (previous_velocity_.size() != 3 * cells) previous_velocity_.assign(3 * cells, 0.0);
  std::vector<double> now(3 * cells);
  std::size_t q = 0;
  coupler::for_each_cell(own_, [&](int i, int j, int k) {
    for (int c = 0; c < 3; ++c) now[3 * q + std::size_t(c)] = U(c, i, j, k);
    ++q;
  });
  if (!have_previous_) previous_velocity_ = now;
  Field &p = s.p();
  auto pressure = [&](int i, int j, int k) { return p(i, j, k); };
  int offset = 0;
  for (const auto &f : c_.coupling.fields_out) {
    // one loop per field (the name is looked at once, not per cell)
    auto each = [&](auto &&body) {
      q = 0;
      coupler::for_each_cell(own_, [&](int i, int j, int k) {
        body(i, j, k);
        ++q;
      });
    };
    if (f.name == "u") {
      each([&](int i, int j, int k) {
        for (int c = 0; c < 3; ++c) out.at(offset + c, i, j, k) = now[3 * q + std::size_t(c)];
      });
    } else if (f.name == "grad_p") {
      each([&](int i, int j, int k) {
        for (int d = 0; d < 3; ++d) out.at(offset + d, i, j, k) = derivative(pressure, d, i, j, k);
      });
    } else if (f.name == "DuDt") {
      // du/dt + (u . grad) u at the cell centre
      each([&](int i, int j, int k) {
        for (int c = 0; c < 3; ++c) {
          auto uc = [&](int a, int b, int e) { return U(c, a, b, e); };
          double adv = 0;
          for (int d = 0; d < 3; ++d)
            adv += now[3 * q + std::size_t(d)] * derivative(uc, d, i, j, k);
          out.at(offset + c, i, j, k) =
              (now[3 * q + std::size_t(c)] - previous_velocity_[3 * q + std::size_t(c)]) / dt + adv;
        }
      });
    } else if (f.name == "vorticity") {
      auto ux = [&](int a, int b, int e) { return U(0, a, b, e); };
      auto uy = [&](int a, int b, int e) { return U(1, a, b, e); };
      auto uz = [&](int a, int b, int e) { return U(2, a, b, e); };
      each([&](int i, int j, int k) {
        out.at(offset + 0, i, j, k) = derivative(uz, 1, i, j, k) - derivative(uy, 2, i, j, k);
        out.at(offset + 1, i, j, k) = derivative(ux, 2, i, j, k) - derivative(uz, 0, i, j, k);
        out.at(offset + 2, i, j, k) = derivative(uy, 0, i, j, k) - derivative(ux, 1, i, j, k);
      });
    } else if (f.name == "eps_l") {
      const Field &eps = s.eps();
      each([&](int i, int j, int k) { out.at(offset, i, j, k) = eps(i, j, k); });
    } else if (f.name == "p") {
      each([&](int i, int j, int k) { out.at(offset, i, j, k) = p(i, j, k); });
    }
    offset += f.components;
  }
  previous_velocity_.swap(now);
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

DepositReport CouplingFields::apply(const coupler::FixedArray &deposits, ProjectionSolver &s) {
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
