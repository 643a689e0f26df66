// The flow case file: what every key means, its default and its valid range (docs/case-file.md).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "bubbly/coupler/grid.h"
#include "bubbly/coupler/handshake.h"
#include "grid/boundary.h"
#include "input/input.h"

namespace bubbly::flow {

struct Case {
  std::string path;
  coupler::GridSpec grid;
  std::array<double, 3> domain_lo{}, domain_hi{};
  double dt = 0;
  long steps = 0;
  double steady_tolerance = 0;  // stop when max |du/dt| falls below it (0: never)
  struct Fluid {
    double density = 1000.0;
    double viscosity = 1.0e-3;  // dynamic, Pa s
    std::array<double, 3> gravity{0, 0, 0};
  } fluid;
  // A prescribed liquid fraction eps_l(x, t) for runs without bubbles (tests, porous zones).
  struct LiquidFraction {
    std::string type = "uniform";  // uniform | step | wave
    double value = 1.0;            // uniform
    int axis = 0;                  // step, wave
    double position = 0;           // step
    double below = 1.0, above = 1.0;
    double amplitude = 0;  // wave: (1 - A) - A sin^2(pi t / period) cos(2 pi waves s / L)
    double period = 1.0;
    int waves = 1;
  } liquid_fraction;
  struct Solver {
    std::string scheme = "projection";
    double pressure_tolerance = 1e-8;
    int pressure_max_iterations = 500;
    std::string pressure_preconditioner = "multigrid";  // multigrid | amg
    std::string pressure_solver = "cg";                 // cg | gmres
    std::string convection = "barton";                  // barton | central | quick
    std::string les = "none";                           // none | vreman
    double vreman_cs = 0.1;
    // SIMPLE (seed §3.3.1): implicit momentum by Belos, outer iterations per step
    std::string momentum_solver = "bicgstab";  // bicgstab | gmres
    double momentum_tolerance = 1e-8;
    int momentum_max_iterations = 200;
    double simple_tolerance = 1e-6;
    int simple_max_iterations = 50;
    double relax_velocity = 0.7, relax_pressure = 0.3;
    // a step whose CFL exceeds this (or whose velocity is not finite) stops the run
    double max_cfl = 1.0;
  } solver;
  Boundaries boundaries;
  struct Initial {
    std::string type = "rest";
    double velocity = 1.0;  // amplitude for taylor-green
  } initial;
  struct Output {
    std::string directory = "out";
    long every = 0;  // steps between field outputs; 0: only the last step
    long progress_every = 1;
    long checkpoint_every = 0;  // steps between checkpoints (0: none)
    double average_from = -1;   // time from which running averages are taken (< 0: never)
  } output;
  // How scripts/bubbly runs the case coupled (bubbly-flow itself only checks it): the LAMMPS
  // input and the post-processing script, paths relative to the case file ("" : none).
  struct Launch {
    std::string lammps;
    std::string post;
  } launch;
  struct Coupling {
    int substeps = 1;
    int halo = 1;
    double watchdog = 300;
    bool adaptive_watchdog = true;  // watchdog not stated: the step exchanges' limit adapts
    // the gas's share of the pressure increment: "implicit" (projection: the liquid takes it
    // with weight 1 in the projection, stable at any gas fraction) or "lagged" (through the
    // bubbles' reaction one flow step later, seed eq. 4 as written; SIMPLE's only choice)
    std::string gas_pressure = "implicit";
    // the gas's volume flux in the liquid's continuity: "lagged" (the bubbles' last steps as
    // they moved, d eps/dt of seed eq. 3 as written) or "implicit" (the gas also moves with
    // this flow step's change of the liquid velocity, as drag-bound bubbles do over the next
    // bubble steps). Lagged, the liquid's displacement flow of step n + 1 answers the gas
    // motion of step n: a period-two mode that grows once eps_g / eps_l times the bubbles'
    // response passes 1 (0.5 with BDF2's d eps/dt); "implicit" needs gas_pressure = "implicit"
    // (docs/case-file.md, "Coupled runs").
    std::string gas_flux = "lagged";
    // dense-region guard, needed with "lagged" only (default 0.55 there, 0 = off otherwise):
    // eps_l from the bubbles is kept at or above this. The lagged reaction of light bubbles is
    // about -eps_g grad p^n, so against the implicit -eps_l grad p^{n+1} a pressure oscillation
    // grows by eps_g / eps_l per step (0.82 at 0.55). With 0.3 the 5 mm T1 column diverged at
    // t = 1.73 s where gas piled up under a slit (docs/case-file.md). It removes gas from eps_l
    // (reported in the log).
    double min_liquid_fraction = 0.0;
    std::vector<coupler::FieldSpec> fields_out, fields_in;
  } coupling;
  struct SelfTest {
    bool enabled = false;
    std::int64_t atoms = 0;
    long abort_at_step = -1;
  } selftest;
};

// The prescribed liquid fraction at a point and time.
double liquid_fraction_at(const Case &c, const std::array<double, 3> &x, double t);

// Reads and validates the whole case; `overrides` are "section.key=value" from --set.
Case read_case(const std::string &path, const std::vector<std::string> &overrides);

}  // namespace bubbly::flow
