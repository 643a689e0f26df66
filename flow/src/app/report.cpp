// What a run prints on rank 0 (report.h).
#include "app/report.h"

#include <time.h>

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <vector>

namespace bubbly::flow {

void print_progress(const RunState &run, long step_done, const StepReport &rep,
                    double exchange_seconds, double wall, double elapsed) {
  const Case &c = run.c;
  const bool solver = bool(run.solver);
  std::printf("step %ld/%ld  t = %.6g s", step_done, c.steps, step_done * c.dt);
  if (solver) std::printf("  CFL %.3g", rep.cfl);
  if (solver && c.solver.scheme == "simple")
    std::printf("  SIMPLE %d it (mass %.2e, du %.2e)  mom: %d it", rep.outer_iterations,
                rep.outer_mass_residual, rep.outer_change, rep.momentum_iterations);
  if (solver)
    std::printf("  p: %d it, res %.2e  div %.2e  du/dt %.3e", rep.pressure_iterations,
                rep.pressure_residual, rep.max_divergence, rep.change);
  if (exchange_seconds >= 0)  // per exchange of this run (a resumed one counts from its restart)
    std::printf("  exchange %.3g ms",
                1e3 * exchange_seconds / double(std::max(1L, step_done - run.first_step)));
  if (run.coupling)
    std::printf("  gas %.9e m^3 (max eps_g %.3f)  F_liquid (%.6e, %.6e, %.6e) N",
                run.last_deposits.gas_volume, run.last_deposits.max_gas_fraction,
                run.last_deposits.force[0], run.last_deposits.force[1], run.last_deposits.force[2]);
  std::printf("  wall %.3g ms/step  ETA %.1f s\n", 1e3 * wall,
              elapsed / double(step_done - run.first_step) * double(c.steps - step_done));
  std::fflush(stdout);
}

void print_liquid_summary(const RunState &run, const StepReport &last) {
  const Case &c = run.c;
  if (!run.solver || run.rank != 0) return;
  bool open = false;
  for (const auto &axis : c.boundaries.face)
    for (const auto &b : axis) open = open || b.type == BoundaryType::inflow;
  if (open || c.boundaries.any_outlet()) {
    // the liquid volume balance of the last step: the outward fluxes sum to -d/dt of the
    // liquid volume (zero for a fixed eps_l), to the pressure solver's tolerance
    const auto &q = last.outflow;
    double net = 0, in = 0;
    for (double f : q) {
      net += f;
      in += f < 0 ? -f : 0.0;
    }
    std::printf(
        "boundary fluxes (out of the box, m^3/s): x_lo %.12e x_hi %.12e y_lo %.12e "
        "y_hi %.12e z_lo %.12e z_hi %.12e; in %.12e net %.3e\n",
        q[0], q[1], q[2], q[3], q[4], q[5], in, net);
  }
  const auto &t = run.solver->times();
  std::printf(
      "timers (rank 0, s): momentum %.3f  halo %.3f  pressure %.3f  projection+checks %.3f  "
      "pressure operator refresh %.3f\n",
      t.momentum, t.halo, t.pressure, t.correction, t.operator_refresh);
}

void print_coupling_totals(const RunState &run) {
  if (!run.coupling || run.rank != 0) return;
  const auto &p = run.liquid_impulse;
  std::printf(
      "coupling totals: impulse given to the liquid (%.15e, %.15e, %.15e) N s; gas "
      "volume on the grid %.15e m^3\n",
      p[0], p[1], p[2], run.last_deposits.gas_volume);
}

double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void print_cpu(const RunState &run, double cpu_seconds) {
  std::vector<double> each(run.rank == 0 ? std::size_t(run.size) : 0);
  MPI_Gather(&cpu_seconds, 1, MPI_DOUBLE, each.data(), 1, MPI_DOUBLE, 0, run.comm);
  if (run.rank != 0) return;
  const double most = *std::max_element(each.begin(), each.end());
  const double mean = std::accumulate(each.begin(), each.end(), 0.0) / double(run.size);
  std::printf("cpu per rank (s, the step loop): min %.6g mean %.6g max %.6g (max/mean %.3f)",
              *std::min_element(each.begin(), each.end()), mean, most,
              mean > 0 ? most / mean : 1.0);
  if (run.size <= 64) {
    std::printf("; by rank:");
    for (double x : each) std::printf(" %.6g", x);
  }
  std::printf("\n");
}

}  // namespace bubbly::flow
