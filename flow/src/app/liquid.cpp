// The liquid side of a run, from the case (liquid.h).
#include "app/liquid.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace bubbly::flow {

FlowSettings flow_settings(const Case &c, bool coupled) {
  FlowSettings fs;
  fs.scheme = c.solver.scheme;
  fs.momentum_solver = c.solver.momentum_solver;
  fs.momentum_tolerance = c.solver.momentum_tolerance;
  fs.momentum_max_iterations = c.solver.momentum_max_iterations;
  fs.simple_tolerance = c.solver.simple_tolerance;
  fs.simple_max_iterations = c.solver.simple_max_iterations;
  fs.relax_velocity = c.solver.relax_velocity;
  fs.relax_pressure = c.solver.relax_pressure;
  fs.cells = c.grid.cells;
  fs.spacing = c.grid.spacing;
  fs.origin = c.grid.origin;
  fs.density = c.fluid.density;
  fs.viscosity = c.fluid.viscosity;
  fs.gravity = c.fluid.gravity;
  fs.convection = c.solver.convection == "central" ? Convection::central
                  : c.solver.convection == "quick" ? Convection::quick
                                                   : Convection::barton;
  fs.vreman = c.solver.les == "vreman";
  fs.vreman_cs = c.solver.vreman_cs;
  fs.dt = c.dt;
  fs.pressure_tolerance = c.solver.pressure_tolerance;
  fs.pressure_preconditioner = c.solver.pressure_preconditioner;
  fs.pressure_solver = c.solver.pressure_solver;
  fs.pressure_max_iterations = c.solver.pressure_max_iterations;
  fs.boundaries = c.boundaries;
  fs.mixture_pressure = coupled && !c.selftest.enabled && c.solver.scheme == "projection" &&
                        c.coupling.gas_pressure == "implicit";
  fs.implicit_gas_flux = fs.mixture_pressure && c.coupling.gas_flux == "implicit";
  return fs;
}

void set_liquid_fraction(const Case &c, FlowSolver &solver, double t) {
  const auto &g = c.grid;
  coupler::for_each_cell(solver.layout().owned, [&](int i, int j, int k) {
    const std::array<double, 3> x{g.origin[0] + (i + 0.5) * g.spacing[0],
                                  g.origin[1] + (j + 0.5) * g.spacing[1],
                                  g.origin[2] + (k + 0.5) * g.spacing[2]};
    solver.eps()(i, j, k) = liquid_fraction_at(c, x, t);
  });
}

void set_initial_velocity(const Case &c, FlowSolver &solver) {
  set_liquid_fraction(c, solver, 0.0);
  solver.accept_liquid_fraction();
  if (c.initial.type == "uniform")
    coupler::for_each_cell(solver.layout().owned,
                           [&](int i, int j, int k) { solver.u()(i, j, k) = c.initial.velocity; });
  if (c.initial.type == "taylor-green") {
    // u = -U cos(kx) sin(ky), v = U sin(kx) cos(ky): decays as exp(-2 nu k^2 t) (2D, periodic)
    const double L = c.domain_hi[0] - c.domain_lo[0], k = 2.0 * M_PI / L, U = c.initial.velocity;
    const auto &g = c.grid;
    coupler::for_each_cell(solver.layout().owned, [&](int i, int j, int kk) {
      const double xf = g.origin[0] + i * g.spacing[0], xc = xf + 0.5 * g.spacing[0];
      const double yf = g.origin[1] + j * g.spacing[1], yc = yf + 0.5 * g.spacing[1];
      solver.u()(i, j, kk) = -U * std::cos(k * xf) * std::sin(k * yc);
      solver.v()(i, j, kk) = U * std::sin(k * xc) * std::cos(k * yf);
    });
  }
  solver.refresh();
}

std::vector<NamedCellData> cell_centred_fields(FlowSolver &s, const coupler::IndexBox &own) {
  std::vector<NamedCellData> out{{"u", {}}, {"v", {}}, {"w", {}}, {"p", {}}, {"eps_l", {}}};
  for (auto &d : out) d.values.reserve(std::size_t(own.cells()));
  coupler::for_each_cell(own, [&](int i, int j, int k) {
    out[0].values.push_back(0.5 * (s.u()(i, j, k) + s.u()(i + 1, j, k)));
    out[1].values.push_back(0.5 * (s.v()(i, j, k) + s.v()(i, j + 1, k)));
    out[2].values.push_back(0.5 * (s.w()(i, j, k) + s.w()(i, j, k + 1)));
    out[3].values.push_back(s.p()(i, j, k));
    out[4].values.push_back(s.eps()(i, j, k));
  });
  return out;
}

// Rank 0: where the liquid enters and leaves, as the solver resolved it onto the grid.
void print_open_boundaries(const Case &c) {
  const char *faces[6] = {"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"};
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const auto &b = c.boundaries.face[std::size_t(d)][std::size_t(side)];
      const char *f = faces[2 * d + side];
      if (b.type == BoundaryType::inflow)
        std::printf("boundary %s: inflow, velocity (%g, %g, %g) m/s, %s profile\n", f,
                    b.velocity[0], b.velocity[1], b.velocity[2],
                    b.profile == InflowProfile::parabolic ? "parabolic" : "uniform");
      if (b.type == BoundaryType::outlet)
        std::printf("boundary %s: outlet, p = %g Pa\n", f, b.pressure);
      const std::size_t ax[2] = {d == 0 ? 1u : 0u, d == 2 ? 1u : 2u};
      for (const auto &p : b.patches) {
        const auto &h = c.grid.spacing;
        const int n = (p.hi[0] - p.lo[0]) * (p.hi[1] - p.lo[1]);
        std::printf(
            "boundary %s: outlet patch, %c cells %d..%d, %c cells %d..%d (%d faces, %g m^2), "
            "p = %g Pa\n",
            f, "xyz"[ax[0]], p.lo[0], p.hi[0] - 1, "xyz"[ax[1]], p.lo[1], p.hi[1] - 1, n,
            n * h[ax[0]] * h[ax[1]], p.pressure);
      }
    }
}

// The memory a run needs, from peak resident sizes measured on 32^3-96^3 grids (one rank,
// the cavity case): about 900 bytes a cell for the projection scheme, 1 450 for SIMPLE, 100
// more with time averages, 400 more for the coupling's fields and deposits, and 100 MiB a rank
// for the libraries. Compared with this node's memory for the ranks that share it.
void check_memory(const Case &c, MPI_Comm local, bool coupled) {
  const double cells = double(c.grid.cells[0]) * c.grid.cells[1] * c.grid.cells[2];
  double per_cell = c.solver.scheme == "simple" ? 1450.0 : 900.0;
  if (c.output.average_from >= 0) per_cell += 100.0;
  if (coupled) per_cell += 400.0;
  int size = 1;
  MPI_Comm_size(local, &size);
  MPI_Comm node;
  MPI_Comm_split_type(local, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int on_node = 1;
  MPI_Comm_size(node, &on_node);
  MPI_Comm_free(&node);
  const double base = 100.0 * (1 << 20);
  const double per_rank = base + per_cell * cells / size;
  const double need = per_rank * on_node;
  const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  if (have > 0 && need > have) {
    const double gib = double(1 << 30);
    const double room = have - base * on_node;  // what a node of this size leaves for cells
    char m[600];
    std::snprintf(
        m, sizeof m,
        "%s: grid.cells = [%d, %d, %d] (%.3g cells) needs about %.3g GiB on each of "
        "the %d rank(s) on this node (%.0f bytes a cell, [solver] scheme = \"%s\"), "
        "%.3g GiB in all, but this node has %.3g GiB: use fewer cells, or about %.0f nodes "
        "of this size",
        c.path.c_str(), c.grid.cells[0], c.grid.cells[1], c.grid.cells[2], cells, per_rank / gib,
        on_node, per_cell, c.solver.scheme.c_str(), need / gib, have / gib,
        room > 0 ? std::ceil(per_cell * cells / room) : 0.0);
    throw InputError(m);
  }
}

}  // namespace bubbly::flow
