// One Belos solve with the project's report (pressure_solver.cpp, linear_system.cpp).
#pragma once

#include <BelosTypes.hpp>
#include <limits>
#include <stdexcept>
#include <string>

#include "solver/pressure_solver.h"

namespace bubbly::flow {

// Runs `solver` on its problem. Belos throws on a NaN residual (on every rank: the norm is
// global), i.e. a diverged step: then x becomes NaN, so the velocities turn non-finite and the
// step's finiteness check names the step and the cell instead of a Trilinos source line. Any
// other exception is passed on.
template <class Solver, class Vector>
SolveReport solve_reporting_nan(Solver &solver, Vector &x) {
  SolveReport rep;
  Belos::ReturnType r = Belos::Unconverged;
  try {
    r = solver.solve();
    rep.residual = solver.achievedTol();
  } catch (const std::exception &e) {
    if (std::string(e.what()).find("NaN") == std::string::npos) throw;  // not a diverged step
    x.putScalar(std::numeric_limits<double>::quiet_NaN());
    rep.residual = std::numeric_limits<double>::quiet_NaN();
  }
  rep.iterations = solver.getNumIters();
  rep.converged = r == Belos::Converged;
  return rep;
}

}  // namespace bubbly::flow
