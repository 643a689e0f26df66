#include "input/case.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <tuple>

#include "bubbly/coupler/contract.h"

namespace bubbly::flow {

double liquid_fraction_at(const Case &c, const std::array<double, 3> &x, double t) {
  const auto &e = c.liquid_fraction;
  const std::size_t a = std::size_t(e.axis);
  if (e.type == "step") return x[a] < e.position ? e.below : e.above;
  if (e.type == "wave") {
    const double L = c.domain_hi[a] - c.domain_lo[a];
    const double s = std::sin(M_PI * t / e.period);
    return (1.0 - e.amplitude) -
           e.amplitude * s * s * std::cos(2.0 * M_PI * e.waves * (x[a] - c.domain_lo[a]) / L);
  }
  return e.value;
}

namespace {

const char *kAxes = "xyz";
const std::vector<std::string> kFaceNames{"x_lo", "x_hi", "y_lo", "y_hi", "z_lo", "z_hi"};

std::string kind_name(BoundaryType t) {
  switch (t) {
    case BoundaryType::wall:
      return "wall";
    case BoundaryType::slip:
      return "slip";
    case BoundaryType::periodic:
      return "periodic";
    case BoundaryType::inflow:
      return "inflow";
    case BoundaryType::outlet:
      return "outlet";
  }
  return "?";
}

std::string range(double a, double b) {
  std::ostringstream m;
  m << "[" << a << ", " << b << "]";
  return m.str();
}

// One [[outlet]] entry: a rectangle on a wall or slip face, in metres along the face's two
// axes (ascending), resolved to the boundary cells whose centres lie inside it.
void read_outlet_patch(Input &in, Case &c, std::size_t number) {
  const std::string sec = "outlet#" + std::to_string(number);
  const std::string face =
      in.choice(sec, "face", std::nullopt, kFaceNames, "the face of the box the outlet is on");
  const int d = face[0] - 'x', side = face.substr(2) == "hi" ? 1 : 0;
  const std::size_t ax[2] = {d == 0 ? 1u : 0u, d == 2 ? 1u : 2u};
  const std::string axes_named = std::string(1, kAxes[ax[0]]) + ", " + kAxes[ax[1]];
  const auto lo =
      in.real2(sec, "lo", std::nullopt,
               "lower corner of the outlet along the face's axes (" + axes_named + "), m");
  const auto hi =
      in.real2(sec, "hi", std::nullopt,
               "upper corner of the outlet along the face's axes (" + axes_named + "), m");
  OutletPatch patch;
  patch.pressure =
      in.real(sec, "pressure", 0.0, Bounds::any(), "static pressure on the outlet, Pa");
  Boundary &b = c.boundaries.face[std::size_t(d)][std::size_t(side)];
  if (b.type == BoundaryType::periodic)
    in.fail(sec, "face",
            "'" + face + "' is periodic; an outlet needs a wall or slip face (set [boundary] " +
                face + " and its partner to \"wall\" or \"slip\")");
  if (b.type == BoundaryType::inflow || b.type == BoundaryType::outlet)
    in.fail(sec, "face",
            "'" + face + "' is an " + kind_name(b.type) +
                " face; outlet patches sit on wall or slip faces" +
                (b.type == BoundaryType::outlet ? " (the whole face is an outlet already)" : ""));
  const std::string extent = std::string(1, kAxes[ax[0]]) + " in " +
                             range(c.domain_lo[ax[0]], c.domain_hi[ax[0]]) + ", " + kAxes[ax[1]] +
                             " in " + range(c.domain_lo[ax[1]], c.domain_hi[ax[1]]) + " m";
  for (std::size_t t = 0; t < 2; ++t) {
    const std::size_t a = ax[t];
    const double L = c.domain_hi[a] - c.domain_lo[a], h = c.grid.spacing[a];
    if (!(hi[t] > lo[t]))
      in.fail(sec, "hi",
              std::string("the rectangle is empty: hi must exceed lo along ") + kAxes[a] + " (" +
                  range(lo[t], hi[t]) + ")");
    if (lo[t] < c.domain_lo[a] - 1e-9 * L || hi[t] > c.domain_hi[a] + 1e-9 * L)
      in.fail(sec, lo[t] < c.domain_lo[a] - 1e-9 * L ? "lo" : "hi",
              "the rectangle " + std::string(1, kAxes[a]) + " in " + range(lo[t], hi[t]) +
                  " m lies off face " + face + ", which spans " + extent);
    // the boundary cells whose centres lie in [lo, hi] (a rounding slack of 1e-9 cells)
    const double first = (lo[t] - c.domain_lo[a]) / h - 0.5,
                 last = (hi[t] - c.domain_lo[a]) / h - 0.5;
    const int n = c.grid.cells[a];
    patch.lo[t] = std::clamp(int(std::ceil(first - 1e-9)), 0, n);
    patch.hi[t] = std::clamp(int(std::floor(last + 1e-9)) + 1, 0, n);
    if (patch.hi[t] <= patch.lo[t]) {
      std::ostringstream m;
      m << "the rectangle holds no cell centre along " << kAxes[a] << " (cells are " << h
        << " m wide; an outlet is the boundary cells whose centres lie inside it)";
      in.fail(sec, "hi", m.str());
    }
  }
  for (std::size_t q = 0; q < b.patches.size(); ++q) {
    const OutletPatch &o = b.patches[q];
    if (patch.lo[0] < o.hi[0] && o.lo[0] < patch.hi[0] && patch.lo[1] < o.hi[1] &&
        o.lo[1] < patch.hi[1])
      in.fail(sec, "lo", "overlaps an earlier [[outlet]] on " + face);
  }
  b.patches.push_back(patch);
}

void read_boundaries(Input &in, Case &c) {
  const std::vector<std::string> kinds{"wall", "slip", "periodic", "inflow", "outlet"};
  const std::vector<std::string> profiles{"uniform", "parabolic"};
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const std::string key = kFaceNames[std::size_t(2 * d + side)];
      auto &b = c.boundaries.face[std::size_t(d)][std::size_t(side)];
      const std::string kind =
          in.choice("boundary", key, "wall", kinds, "boundary type of this face of the box");
      b.type = kind == "wall"       ? BoundaryType::wall
               : kind == "slip"     ? BoundaryType::slip
               : kind == "periodic" ? BoundaryType::periodic
               : kind == "inflow"   ? BoundaryType::inflow
                                    : BoundaryType::outlet;
      b.velocity = in.real3("boundary", key + "_velocity", std::array<double, 3>{0, 0, 0},
                            "wall velocity (its tangential part moves the wall) or inflow "
                            "velocity, m/s");
      const std::string profile =
          in.choice("boundary", key + "_profile", "uniform", profiles,
                    "inflow profile: uniform, or parabolic across wall-bounded directions");
      b.profile = profile == "parabolic" ? InflowProfile::parabolic : InflowProfile::uniform;
      b.pressure = in.real("boundary", key + "_pressure", 0.0, Bounds::any(),
                           "static pressure of a whole-face outlet, Pa");
      const bool moves = b.velocity[0] != 0 || b.velocity[1] != 0 || b.velocity[2] != 0;
      if (b.type == BoundaryType::outlet && moves)
        in.fail("boundary", key + "_velocity",
                "the velocity through an outlet follows from the flow; remove this key");
      if (b.type != BoundaryType::inflow && b.velocity[std::size_t(d)] != 0.0)
        in.fail("boundary", key + "_velocity",
                "a wall cannot move along its normal; for a prescribed velocity through the "
                "face set " +
                    key + " = \"inflow\"");
      if (b.type != BoundaryType::inflow && b.profile != InflowProfile::uniform)
        in.fail("boundary", key + "_profile", "only an inflow face has a profile");
      if (b.type != BoundaryType::outlet && in.has("boundary", key + "_pressure"))
        in.fail("boundary", key + "_pressure",
                "only a whole-face outlet has a pressure here; a patch of a wall is an "
                "[[outlet]] entry with its own pressure");
    }
  for (int d = 0; d < 3; ++d) {
    const std::string lo = kFaceNames[std::size_t(2 * d)], hi = kFaceNames[std::size_t(2 * d + 1)];
    const bool plo = c.boundaries.face[std::size_t(d)][0].type == BoundaryType::periodic;
    const bool phi = c.boundaries.face[std::size_t(d)][1].type == BoundaryType::periodic;
    if (plo != phi)
      in.fail("boundary", plo ? lo : hi,
              "periodic on one side only: set both " + lo + " and " + hi + " to \"periodic\"");
  }
  // a parabolic inflow needs a direction across it bounded by no-slip walls on both ends
  for (int d = 0; d < 3; ++d)
    for (int side = 0; side < 2; ++side) {
      const auto &b = c.boundaries.face[std::size_t(d)][std::size_t(side)];
      if (b.type != BoundaryType::inflow || b.profile != InflowProfile::parabolic) continue;
      bool walled = false;
      for (int a = 0; a < 3; ++a)
        walled =
            walled || (a != d && c.boundaries.face[std::size_t(a)][0].type == BoundaryType::wall &&
                       c.boundaries.face[std::size_t(a)][1].type == BoundaryType::wall);
      if (!walled)
        in.fail("boundary", kFaceNames[std::size_t(2 * d + side)] + "_profile",
                "a parabolic profile needs walls on both ends of an axis across the face");
    }

  const std::size_t patches =
      in.table_array("outlet", "static-pressure outlets on parts of wall or slip faces");
  for (std::size_t n = 1; n <= patches; ++n) read_outlet_patch(in, c, n);

  // without an outlet the liquid volume is fixed: the prescribed inflows must balance
  if (!c.boundaries.any_outlet()) {
    double net = 0, total = 0;
    std::string first;
    for (int d = 0; d < 3; ++d)
      for (int side = 0; side < 2; ++side) {
        const auto &b = c.boundaries.face[std::size_t(d)][std::size_t(side)];
        if (b.type != BoundaryType::inflow) continue;
        const double area = (c.domain_hi[0] - c.domain_lo[0]) * (c.domain_hi[1] - c.domain_lo[1]) *
                            (c.domain_hi[2] - c.domain_lo[2]) /
                            (c.domain_hi[std::size_t(d)] - c.domain_lo[std::size_t(d)]);
        const double in_flux = (side == 0 ? 1.0 : -1.0) * b.velocity[std::size_t(d)] * area;
        net += in_flux;
        total += std::fabs(in_flux);
        if (first.empty()) first = kFaceNames[std::size_t(2 * d + side)];
      }
    if (std::fabs(net) > 1e-9 * total) {
      std::ostringstream m;
      m << "the inflows bring " << net
        << " m^3/s into the box and no face has an outlet; the liquid is incompressible: make "
           "a face an \"outlet\" or add an [[outlet]] patch";
      in.fail("boundary", first, m.str());
    }
  }
}

}  // namespace

Case read_case(const std::string &path, const std::vector<std::string> &overrides) {
  Input in(path);
  for (const auto &o : overrides) in.override_value(o);
  Case c;
  c.path = path;

  c.domain_lo =
      in.real3("domain", "lo", std::array<double, 3>{0, 0, 0}, "lower corner of the box, m");
  c.domain_hi = in.real3("domain", "hi", std::nullopt, "upper corner of the box, m");
  for (int d = 0; d < 3; ++d)
    if (!(c.domain_hi[d] > c.domain_lo[d]))
      in.fail("domain", "hi",
              "must exceed lo in every direction (direction " + std::to_string(d) + ")");

  c.grid.cells =
      in.int3("grid", "cells", std::nullopt, Bounds::at_least(1), "cell counts nx, ny, nz");
  c.grid.origin = c.domain_lo;
  for (int d = 0; d < 3; ++d)
    c.grid.spacing[d] = (c.domain_hi[d] - c.domain_lo[d]) / c.grid.cells[d];
  if (in.has("grid", "spacing")) {
    const auto h =
        in.real3("grid", "spacing", std::nullopt, "cell size dx, dy, dz, m (optional check)");
    for (int d = 0; d < 3; ++d)
      if (std::fabs(h[d] * c.grid.cells[d] - (c.domain_hi[d] - c.domain_lo[d])) >
          1e-9 * (c.domain_hi[d] - c.domain_lo[d])) {
        std::ostringstream m;
        m << "the grid does not fit the domain: " << c.grid.cells[d] << " cells x " << h[d]
          << " m = " << c.grid.cells[d] * h[d] << " m, but the domain is "
          << c.domain_hi[d] - c.domain_lo[d] << " m long in direction " << d;
        in.fail("grid", "spacing", m.str());
      }
  } else {
    in.real3("grid", "spacing", std::array<double, 3>{0, 0, 0},
             "cell size dx, dy, dz, m (optional check)");
  }

  c.dt = in.real("time", "dt", std::nullopt, Bounds::positive(), "flow time step dt_flow, s");
  c.steps = in.integer("time", "steps", std::nullopt, Bounds::at_least(0), "number of flow steps");

  c.steady_tolerance = in.real("time", "steady_tolerance", 0.0, Bounds::at_least(0),
                               "stop once max |du/dt| (m/s^2) is below this; 0 runs all steps");

  c.fluid.density =
      in.real("fluid", "density", 1000.0, Bounds::positive(), "liquid density, kg/m^3");
  c.fluid.viscosity =
      in.real("fluid", "viscosity", 1.0e-3, Bounds::positive(), "liquid dynamic viscosity, Pa s");

  c.fluid.gravity = in.real3("fluid", "gravity", std::array<double, 3>{0, 0, 0},
                             "gravitational acceleration, m/s^2, e.g. [0, 0, -9.81]");

  {
    auto &e = c.liquid_fraction;
    const std::vector<std::string> kinds{"uniform", "step", "wave"};
    e.type = in.choice("liquid_fraction", "type", "uniform", kinds,
                       "prescribed liquid fraction when no bubbles are coupled");
    const Bounds fraction{0.0, 1.0, true};
    e.value = in.real("liquid_fraction", "value", 1.0, fraction, "uniform liquid fraction");
    const std::vector<std::string> axis_names{"x", "y", "z"};
    const std::string axis =
        in.choice("liquid_fraction", "axis", "x", axis_names, "axis of the step or wave");
    e.axis = axis == "x" ? 0 : axis == "y" ? 1 : 2;
    e.position = in.real("liquid_fraction", "position", 0.0, Bounds::any(), "step position, m");
    e.below = in.real("liquid_fraction", "below", 1.0, fraction, "liquid fraction below the step");
    e.above = in.real("liquid_fraction", "above", 1.0, fraction, "liquid fraction above the step");
    e.amplitude = in.real("liquid_fraction", "amplitude", 0.0, {0.0, 0.4999, false},
                          "wave amplitude A (the fraction stays within [1 - 2A, 1])");
    e.period = in.real("liquid_fraction", "period", 1.0, Bounds::positive(), "wave period, s");
    e.waves = int(in.integer("liquid_fraction", "waves", 1, {1.0, 1e6, false},
                             "wavelengths across the domain"));
  }

  const std::vector<std::string> schemes{"projection", "simple", "none"};
  c.solver.scheme = in.choice("solver", "scheme", "projection", schemes,
                              "pressure-velocity coupling: projection, simple ('none' holds the "
                              "liquid at rest)");
  c.solver.pressure_tolerance = in.real("solver", "pressure_tolerance", 1e-8, {0.0, 1.0, true},
                                        "relative residual of the pressure solve");
  c.solver.pressure_max_iterations = int(in.integer("solver", "pressure_max_iterations", 500,
                                                    {1.0, 1e6, false}, "CG iteration limit"));
  const std::vector<std::string> preconditioners{"multigrid", "amg"};
  c.solver.pressure_preconditioner =
      in.choice("solver", "pressure_preconditioner", "multigrid", preconditioners,
                "preconditioner of the pressure CG: geometric multigrid or MueLu AMG");
  const std::vector<std::string> pressure_krylov{"cg", "gmres"};
  c.solver.pressure_solver = in.choice("solver", "pressure_solver", "cg", pressure_krylov,
                                       "Belos solver of the pressure equation");

  const std::vector<std::string> krylov{"bicgstab", "gmres"};
  c.solver.momentum_solver = in.choice("solver", "momentum_solver", "bicgstab", krylov,
                                       "Belos solver of the SIMPLE momentum equations");
  c.solver.momentum_tolerance =
      in.real("solver", "momentum_tolerance", 1e-8, {0.0, 1.0, true},
              "relative residual (to the right-hand side) of the SIMPLE momentum solves");
  c.solver.momentum_max_iterations =
      int(in.integer("solver", "momentum_max_iterations", 200, {1.0, 1e6, false},
                     "iteration limit of the SIMPLE momentum solves"));
  c.solver.simple_tolerance = in.real("solver", "simple_tolerance", 1e-6, {0.0, 1.0, true},
                                      "SIMPLE outer iterations stop when the relative velocity "
                                      "change and mass residual are below it");
  c.solver.simple_max_iterations =
      int(in.integer("solver", "simple_max_iterations", 50, {1.0, 1e6, false},
                     "SIMPLE outer iterations per time step at most"));
  c.solver.relax_velocity = in.real("solver", "relax_velocity", 0.7, {0.0, 1.0, true},
                                    "SIMPLE under-relaxation alpha_u of the momentum equations");
  c.solver.relax_pressure = in.real("solver", "relax_pressure", 0.3, {0.0, 1.0, true},
                                    "SIMPLE under-relaxation alpha_p of the pressure correction");
  c.solver.max_cfl =
      in.real("solver", "max_cfl", c.solver.scheme == "simple" ? 100.0 : 1.0, Bounds::positive(),
              "stop the run when a step's CFL number exceeds this");

  const std::vector<std::string> convections{"barton", "central", "quick"};
  c.solver.convection =
      in.choice("solver", "convection", "barton", convections,
                "face value of the convected velocity: barton (the seed's, bounded), central "
                "(second order) or quick (third order, upwind-biased)");

  const std::vector<std::string> les_models{"none", "vreman"};
  c.solver.les = in.choice("solver", "les", "none", les_models,
                           "sub-grid model: none, or vreman (seed eq. 7)");
  c.solver.vreman_cs = in.real("solver", "vreman_cs", 0.1, {0.0, 1.0, true},
                               "Smagorinsky constant Cs of the Vreman model");

  read_boundaries(in, c);

  const std::vector<std::string> initials{"rest", "taylor-green", "uniform"};
  c.initial.type = in.choice("initial", "type", "rest", initials, "initial liquid velocity");
  c.initial.velocity = in.real("initial", "velocity", 1.0, Bounds::any(),
                               "velocity scale of the initial field, m/s");

  if (c.solver.scheme == "projection") {
    // AB2 on y' = lambda y is stable on the real axis for -1 <= lambda dt <= 0. The grid-scale
    // (odd-even) mode has the most negative eigenvalue: central diffusion gives -nu 4/h^2 per
    // axis, and Barton's limiter, which sees an extremum at every cell of that mode, turns
    // upwind there and adds -2|U|/h per axis. So dt (nu sum 4/h^2 + U sum 2/h) <= 1 (for the
    // 1D upwind-diffusion model this is the exact AB2 limit at every cell Peclet number; the
    // diffusion-only bound let a channel at Pe ~ 2 go odd-even unstable at 0.9 of it). U is
    // the free-stream speed the case sets: inflows (a parabolic profile's peak) and the initial
    // field. A moving wall's speed is left out: it acts in a thin layer (the cavity lid), where
    // the run-time CFL guard ([solver] max_cfl) watches instead.
    double U = 0;
    if (c.initial.type != "rest") U = std::fabs(c.initial.velocity);
    for (int d = 0; d < 3; ++d)
      for (int side = 0; side < 2; ++side) {
        const auto &b = c.boundaries.face[std::size_t(d)][std::size_t(side)];
        if (b.type != BoundaryType::inflow) continue;
        double v = std::max(
            {std::fabs(b.velocity[0]), std::fabs(b.velocity[1]), std::fabs(b.velocity[2])});
        if (b.profile == InflowProfile::parabolic)
          for (int a = 0; a < 3; ++a)
            if (a != d && c.boundaries.face[std::size_t(a)][0].type == BoundaryType::wall &&
                c.boundaries.face[std::size_t(a)][1].type == BoundaryType::wall)
              v *= 1.5;
        U = std::max(U, v);
      }
    double diffusion = 0, convection = 0;
    for (int d = 0; d < 3; ++d)
      if (c.grid.cells[d] > 1) {
        diffusion += 4.0 / (c.grid.spacing[d] * c.grid.spacing[d]);
        convection += 2.0 / c.grid.spacing[d];
      }
    const double lambda = c.fluid.viscosity / c.fluid.density * diffusion + U * convection;
    if (lambda * c.dt > 1.0) {
      std::ostringstream m;
      m << "too large for the explicit projection scheme: AB2 with explicit diffusion and "
           "Barton convection is stable for dt (nu sum 4/h^2 + U sum 2/h) <= 1, here "
        << lambda * c.dt << " (nu = " << c.fluid.viscosity / c.fluid.density << " m^2/s, U = " << U
        << " m/s from the inflows and the initial field); use dt <= " << 1.0 / lambda
        << " s, or [solver] scheme = \"simple\"";
      in.fail("time", "dt", m.str());
    }
  }

  if (c.liquid_fraction.type == "wave" && !c.boundaries.periodic(c.liquid_fraction.axis))
    in.fail("liquid_fraction", "type",
            "a wave keeps the liquid volume only on a periodic axis; make that axis periodic");
  if (c.initial.type == "taylor-green" &&
      std::fabs((c.domain_hi[0] - c.domain_lo[0]) - (c.domain_hi[1] - c.domain_lo[1])) >
          1e-12 * (c.domain_hi[0] - c.domain_lo[0]))
    in.fail("initial", "type", "taylor-green needs a square x-y domain");

  c.output.directory = in.text("output", "directory", "out", "directory for HDF5/XDMF output");
  c.output.every = in.integer("output", "every", 0, Bounds::at_least(0),
                              "steps between field outputs (0: the last step only)");
  c.output.checkpoint_every =
      in.integer("output", "checkpoint_every", 0, Bounds::at_least(0),
                 "steps between checkpoints <directory>/checkpoint_<step>.h5 (0: none)");
  c.output.average_from = in.real(
      "output", "average_from", -1.0, Bounds::any(),
      "time, s, from which mean_* fields and Reynolds stresses are accumulated (< 0: never)");
  c.output.progress_every = in.integer("output", "progress_every", 1, Bounds::at_least(1),
                                       "steps between progress lines");

  // the launcher's: files beside the case file, which --check finds before a job starts
  for (auto [key, target, meaning] :
       {std::tuple{"lammps", &c.launch.lammps, "the LAMMPS input of the coupled run"},
        std::tuple{"post", &c.launch.post, "post-processing script, run on the output"}}) {
    *target = in.text("launch", key, "", meaning);
    if (target->empty()) continue;
    const auto file = std::filesystem::path(path).parent_path() / *target;
    if (!std::filesystem::is_regular_file(file))
      in.fail("launch", key, "no file " + file.string() + " (paths are relative to the case file)");
  }
  c.coupling.substeps = int(
      in.integer("coupling", "substeps", 20, {1.0, 1e6, false}, "bubble steps per flow step N_i"));
  c.coupling.halo = int(in.integer("coupling", "halo", 2, {0.0, 64.0, false},
                                   "cells added around each LAMMPS sub-domain"));
  // unstated, the step exchanges' limit adapts to the answers seen (coupler.h)
  c.coupling.adaptive_watchdog = !in.has("coupling", "watchdog");
  c.coupling.watchdog = in.real("coupling", "watchdog", 300.0, Bounds::positive(),
                                "seconds to wait for the other program before ending the job");
  auto fields = [&](const char *key, std::vector<std::string> fallback, const char *meaning) {
    std::vector<coupler::FieldSpec> v;
    for (const auto &s : in.strings("coupling", key, fallback, meaning)) {
      try {
        v.push_back(coupler::parse_field(s));
      } catch (const std::invalid_argument &e) {
        in.fail("coupling", key, e.what());
      }
    }
    if (v.empty()) in.fail("coupling", key, "needs at least one field");
    return v;
  };
  namespace contract = coupler::contract;
  auto texts = [](const std::vector<coupler::FieldSpec> &v) {
    std::vector<std::string> t;
    for (const auto &f : v) t.push_back(f.name + ":" + std::to_string(f.components));
    return t;
  };
  c.coupling.fields_out = fields("fields_out", texts(contract::default_fields_out()),
                                 "cell fields sent to the bubbles, name:components");
  c.coupling.fields_in = fields("fields_in", texts(contract::default_fields_in()),
                                "cell fields received from the bubbles");

  // how the liquid takes the gas's share of the pressure gradient (docs/case-file.md, "Coupled
  // runs"): implicit (projection: stable at any gas fraction, no guard needed) or lagged
  // through the bubbles' reaction (SIMPLE's only choice: it needs the guard above 0.5)
  const bool simple = c.solver.scheme == "simple";
  c.coupling.gas_pressure = in.choice(
      "coupling", "gas_pressure", simple ? "lagged" : "implicit", {"implicit", "lagged"},
      "the liquid takes the gas's share of the pressure increment implicitly, or lagged one "
      "flow step through the bubbles' reaction");
  if (simple && c.coupling.gas_pressure == "implicit")
    in.fail("coupling", "gas_pressure",
            "\"implicit\" needs [solver] scheme = \"projection\"; SIMPLE takes \"lagged\" "
            "with [coupling] min_liquid_fraction >= 0.5");
  const bool lagged = c.coupling.gas_pressure == "lagged";
  c.coupling.gas_flux = in.choice(
      "coupling", "gas_flux", "lagged", {"lagged", "implicit"},
      "the gas's volume flux in the liquid's continuity: as the bubbles last moved, or also "
      "with this flow step's change of the liquid velocity");
  if (lagged && c.coupling.gas_flux == "implicit")
    in.fail("coupling", "gas_flux",
            "\"implicit\" needs [coupling] gas_pressure = \"implicit\" (and [solver] scheme = "
            "\"projection\"): the gas moves with the liquid's increment only where the liquid "
            "takes the whole pressure increment");
  c.coupling.min_liquid_fraction =
      in.real("coupling", "min_liquid_fraction", lagged ? 0.55 : 0.0, Bounds{0.0, 1.0, false},
              "the bubbles' liquid fraction is kept at or above this (dense-region guard; it "
              "removes gas from eps_l and says so: only for gas_pressure = \"lagged\")");

  c.selftest.enabled = in.boolean("selftest", "enabled", false, "coupling self-test mode");
  c.selftest.atoms = in.integer("selftest", "atoms", 0, Bounds::at_least(0),
                                "number of LAMMPS atoms, ids 1..atoms, for the exact totals");
  c.selftest.abort_at_step = in.integer("selftest", "abort_at_step", -1, Bounds::at_least(-1),
                                        "make the flow fail at this step (failure tests)");
  if (c.selftest.enabled &&
      coupler::total_components(c.coupling.fields_in) < contract::kSelftestDeposits)
    in.fail("coupling", "fields_in",
            "the self-test deposits " + std::to_string(contract::kSelftestDeposits) +
                " components; list at least " + std::to_string(contract::kSelftestDeposits));
  if (!c.selftest.enabled) {
    // the fields bubbly-flow can compute, and the deposits it understands
    const auto known = contract::flow_fields();
    for (const auto &f : c.coupling.fields_out)
      if (contract::component_offset(known, f) < 0)
        in.fail("coupling", "fields_out",
                "unknown field '" + f.name + ":" + std::to_string(f.components) +
                    "'; bubbly-flow sends " + coupler::format_fields(known));
    if (contract::component_offset(c.coupling.fields_in, contract::kBubbleVolume) < 0 ||
        contract::component_offset(c.coupling.fields_in, contract::kLiquidForce) < 0)
      in.fail("coupling", "fields_in",
              "the bubbles deposit " +
                  coupler::format_fields({contract::kBubbleVolume, contract::kLiquidForce}) +
                  "; list both");
  }

  in.reject_unknown();
  return c;
}

}  // namespace bubbly::flow
