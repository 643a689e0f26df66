// bubbly-flow: the Eulerian side of bubbly. It reads and validates the case, builds the
// Algorithm A.1 decomposition and runs the liquid's step loop, coupled to LAMMPS when LAMMPS
// is there (seed Algorithm 4.1, flow half; DESIGN.md "One flow time step") or alone
// (single-phase). The pieces live beside this file: liquid.h (the solver from the case),
// exchange.h (the handshake and the exchange), checkpointer.h, report.h and selftest.h (the
// coupler's exact self-test, [selftest] enabled).
#include <mpi.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/checkpointer.h"
#include "app/exchange.h"
#include "app/liquid.h"
#include "app/report.h"
#include "app/run_state.h"
#include "app/selftest.h"
#include "bubbly/coupler/decomposition.h"
#include "output/output.h"

#ifndef BUBBLY_VERSION
#define BUBBLY_VERSION "unknown"
#endif

namespace {

using namespace bubbly;
using flow::RunError;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int run(int argc, char **argv, MPI_Comm local, bool coupled) {
  int rank = 0, size = 1;
  MPI_Comm_rank(local, &rank);
  MPI_Comm_size(local, &size);

  CLI::App app{
      "bubbly-flow: volume-averaged Navier-Stokes side of the bubbly Euler-Lagrange model"};
  std::string case_path;
  bool check_only = false;
  std::vector<std::string> overrides;
  app.add_option("case", case_path, "TOML case file")->required();
  app.add_flag("--check", check_only, "validate the case file (and the rank layout) and exit");
  app.add_option("--set", overrides, "override a key: section.key=value (repeatable)");
  std::string restart_path;
  app.add_option("--restart", restart_path,
                 "continue from this checkpoint (checkpoint_N.h5), or 'latest': the newest "
                 "complete one in output.directory (coupled: with LAMMPS's checkpoint_N.lammps)");
  app.set_version_flag("--version", std::string("bubbly-flow ") + BUBBLY_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    if (rank == 0) app.exit(e);
    return e.get_exit_code() == 0 ? 0 : 2;
  }

  const flow::Case c = flow::read_case(case_path, overrides);
  // before any allocation of the grid: a case that cannot fit says so, in --check too
  flow::check_memory(c, local, coupled);
  const auto boxes = coupler::decompose_a1(c.grid.cells, size);
  const coupler::IndexBox mine = boxes[std::size_t(rank)];
  if (check_only) {
    if (rank == 0)
      std::printf("%s: OK: grid %d x %d x %d, %ld steps of %g s, %d flow rank(s)\n", c.path.c_str(),
                  c.grid.cells[0], c.grid.cells[1], c.grid.cells[2], c.steps, c.dt, size);
    return 0;
  }
  if (rank == 0)
    std::printf("bubbly-flow %s: %s, grid %d x %d x %d, %d rank(s), %s\n", BUBBLY_VERSION,
                c.path.c_str(), c.grid.cells[0], c.grid.cells[1], c.grid.cells[2], size,
                coupled ? "coupled to LAMMPS" : "single-phase (no bubbles)");

  // the run's state: the liquid, and the four-way coupling's fields (not in the self-test)
  flow::RunState r(c, local, mine);
  coupler::CellArray fields;
  coupler::FixedArray deposits;
  fields.resize(mine, coupler::total_components(c.coupling.fields_out));
  deposits.resize(mine, coupler::total_components(c.coupling.fields_in));
  std::unique_ptr<flow::FieldWriter> writer;
  if (c.solver.scheme != "none") {
    if (rank == 0) flow::print_open_boundaries(c);
    if (rank == 0 && coupled && !c.selftest.enabled)
      std::printf("coupling: gas_pressure %s, gas_flux %s (docs/case-file.md, \"Coupled runs\")\n",
                  c.coupling.gas_pressure.c_str(), c.coupling.gas_flux.c_str());
    r.solver = std::make_unique<flow::FlowSolver>(local, boxes, flow::flow_settings(c, coupled));
    flow::set_initial_velocity(c, *r.solver);
    writer = std::make_unique<flow::FieldWriter>(local, c.output.directory, c.grid.cells,
                                                 c.grid.origin, c.grid.spacing);
  }
  if (coupled && !c.selftest.enabled) {
    if (!r.solver)
      throw flow::InputError(
          c.path + ": a coupled run needs [solver] scheme = \"projection\" or \"simple\"");
    r.coupling = std::make_unique<flow::CouplingFields>(local, c, mine);
  }
  std::optional<flow::SelfTest> selftest;
  if (c.selftest.enabled) selftest.emplace(c, local, mine);

  flow::Checkpointer checkpoints(r, coupled && !c.selftest.enabled);
  if (!restart_path.empty()) checkpoints.restore(checkpoints.resolve(restart_path));
  std::unique_ptr<flow::Exchange> exchange;
  if (coupled) exchange = std::make_unique<flow::Exchange>(r, bool(writer));
  checkpoints.remove_later();

  long last_written = -1;
  auto write_fields = [&](long step_done) {
    if (!writer || step_done == last_written) return;
    auto data = flow::cell_centred_fields(*r.solver, mine);
    for (auto &d : r.averages.results()) data.push_back(std::move(d));
    const std::string path = writer->write(step_done, r.solver->time(), mine, data);
    last_written = step_done;
    if (rank == 0) std::printf("wrote %s\n", path.c_str());
  };
  if (writer && c.output.every > 0 && r.first_step == 0) write_fields(0);

  flow::StepReport last_report;
  const auto t_start = std::chrono::steady_clock::now();
  const double cpu_start = flow::process_cpu_seconds();
  for (long step = r.first_step; step < c.steps; ++step) {
    const auto t0 = std::chrono::steady_clock::now();
    if (step == c.selftest.abort_at_step && rank == size - 1)
      throw coupler::Error("self-test: injected flow failure at step " + std::to_string(step) +
                           " on rank " + std::to_string(rank));
    // 1. the liquid: eps_l and Phi of the last exchange (coupled; or the checkpoint's), else
    // the case's liquid fraction at the new time
    flow::StepReport rep;
    if (r.solver) {
      if (!r.coupling || (step == 0 && !r.restarted))
        flow::set_liquid_fraction(c, *r.solver, r.solver->time() + c.dt);
      rep = r.solver->step();
      last_report = rep;
      if (!rep.finite || rep.cfl > c.solver.max_cfl) {
        char m[400];
        std::snprintf(
            m, sizeof m,
            "the flow diverged at step %ld (t = %.6g s): %s CFL %.4g at cell (%d, %d, "
            "%d) %s [solver] max_cfl = %g; reduce [time] dt%s",
            step + 1, r.solver->time(), rep.finite ? "the" : "a non-finite velocity,", rep.cfl,
            rep.cfl_cell[0], rep.cfl_cell[1], rep.cfl_cell[2], rep.finite ? "exceeds" : "against",
            c.solver.max_cfl,
            c.solver.scheme == "projection" ? " or use [solver] scheme = \"simple\"" : "");
        throw RunError(m);
      }
      if (c.output.average_from >= 0 && r.solver->time() >= c.output.average_from - 1e-12 * c.dt)
        r.averages.add(flow::cell_centred_fields(*r.solver, mine));
    }
    // 2.-4. the fields to the bubbles, their N_i steps in LAMMPS, their deposits back
    if (r.coupling) r.coupling->fill(*r.solver, fields);
    if (selftest) selftest->fill(step, fields);
    if (exchange) {
      exchange->swap(step, fields, deposits);
      if (selftest) selftest->check(deposits, step);
      if (r.coupling) {
        r.last_deposits = r.coupling->apply(deposits, *r.solver);
        for (int d = 0; d < 3; ++d)
          r.liquid_impulse[std::size_t(d)] += r.last_deposits.force[d] * c.dt;
        if (step == 0 && exchange->initial_bubbles() > 0) {
          // a warm start: the bubbles were there at t = 0, so their gas is the initial liquid
          // fraction (no d eps/dt from 1 to it, which would push the liquid out at once)
          r.solver->accept_liquid_fraction();
          if (rank == 0)
            std::printf(
                "warm start: the %ld bubbles LAMMPS began with (%.6e m^3 of gas) set the "
                "initial liquid fraction\n",
                exchange->initial_bubbles(), r.last_deposits.gas_volume);
        }
        if (rank == 0 && r.last_deposits.guarded_cells > 0)
          std::printf(
              "step %ld: liquid-fraction guard raised eps_l to %g in %ld cell(s), "
              "leaving out %.6e m^3 of gas\n",
              step + 1, c.coupling.min_liquid_fraction, r.last_deposits.guarded_cells,
              r.last_deposits.guarded_volume);
      }
    }
    // the step's report and outputs
    const double wall = seconds_since(t0), elapsed = seconds_since(t_start);
    const bool steady =
        r.solver && !exchange && c.steady_tolerance > 0 && rep.change < c.steady_tolerance;
    if (rank == 0 && ((step + 1) % c.output.progress_every == 0 || step + 1 == c.steps || steady))
      flow::print_progress(r, step + 1, rep, exchange ? exchange->seconds() : -1.0, wall, elapsed);
    if (c.output.every > 0 && (step + 1) % c.output.every == 0) write_fields(step + 1);
    if (r.solver && c.output.checkpoint_every > 0 && (step + 1) % c.output.checkpoint_every == 0)
      checkpoints.write(step + 1);
    if (steady) {
      if (rank == 0)
        std::printf("steady state: max |du/dt| = %.3e < %.3e after %ld steps\n", rep.change,
                    c.steady_tolerance, step + 1);
      write_fields(step + 1);
      break;
    }
    if (step + 1 == c.steps) write_fields(step + 1);
  }
  flow::print_cpu(r, flow::process_cpu_seconds() - cpu_start);
  flow::print_liquid_summary(r, last_report);
  if (exchange) {
    exchange->finish();
    flow::print_coupling_totals(r);
    if (selftest) selftest->report(exchange->link().stats().rebuilds - 1);
  }
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  // The flow is colour 0 of the -mpicolor split that LAMMPS (-m 1) makes on MPI_COMM_WORLD.
  int world_rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &world_rank);
  MPI_Comm local = MPI_COMM_NULL;
  MPI_Comm_split(MPI_COMM_WORLD, 0, world_rank, &local);
  const bool coupled = coupler::Coupler::peer_exists(local);
  int rank = 0;
  MPI_Comm_rank(local, &rank);
  int status = 0;
  try {
    status = run(argc, argv, local, coupled);
  } catch (const flow::InputError &e) {
    if (rank == 0) std::fprintf(stderr, "bubbly-flow: error: %s\n", e.what());
    status = 2;
  } catch (const RunError &e) {
    if (rank == 0) std::fprintf(stderr, "bubbly-flow: error: %s\n", e.what());
    status = 3;
  } catch (const coupler::HandshakeError &) {
    std::fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, 1);  // the message is out already, on both sides
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bubbly-flow: error on rank %d: %s\n", rank, e.what());
    std::fflush(stderr);
    // one rank may fail alone (a lost peer, a failed check): end every process of the job
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  std::fflush(stdout);
  if (status != 0) {
    std::fflush(stderr);
    if (coupled) MPI_Abort(MPI_COMM_WORLD, status);  // LAMMPS would wait for us forever
    MPI_Finalize();
    return status;
  }
  // LAMMPS's main ends with MPI_Barrier(MPI_COMM_WORLD); meet it there
  if (coupled) MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
  return 0;
}
