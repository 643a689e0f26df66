// The pressure Poisson equation of the projection step, -lap(phi) = -rhs on the cell grid with
// zero normal gradient at walls and inflows and phi = 0 at outlets (singular without any
// outlet), solved by CG preconditioned with one V-cycle of the geometric multigrid (multigrid.h,
// the default; our own CG loop on plain arrays), or by Belos CG or GMRES with MueLu
// smoothed-aggregation AMG (Trilinos Tpetra + Belos + MueLu), or Belos GMRES with the
// multigrid. With linear_system.cpp the only translation units that see Trilinos headers.
#pragma once

#include <mpi.h>

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "grid/field.h"

namespace bubbly::flow {

class HaloExchange;
struct Boundaries;

struct SolveReport {
  int iterations = 0;
  double residual = 0;  // achieved relative residual
  bool converged = false;
};

class PressureSolver {
 public:
  PressureSolver(MPI_Comm comm, HaloExchange &halo, const Boundaries &bc,
                 const std::array<int, 3> &cells, const std::array<double, 3> &spacing,
                 const std::vector<IndexBox> &boxes, double tolerance, int max_iterations,
                 const std::string &preconditioner = "multigrid",  // or "amg"
                 const std::string &method = "cg");                // or "gmres"
  ~PressureSolver();
  // Sets the face weights of div(eps_f grad) from the cell liquid fraction (halo filled) and
  // refreshes the preconditioner (multigrid: new coarse weights; AMG: same aggregates, new
  // values).
  void set_liquid_fraction(const Field &eps);
  // Sets general face weights (SIMPLE: eps_f^2 / a_P): w[d](i, j, k) on the low d-face of cell
  // (i, j, k), filled on the faces of owned cells and their high neighbours (halo, and the
  // outlet faces beyond a high boundary); then solve() solves div(w grad phi) = rhs.
  void set_face_weights(const std::array<const Field *, 3> &w);
  // Solves div(eps_f grad phi) = rhs over the owned cells; phi holds the initial guess and the
  // result.
  SolveReport solve(const Field &rhs, Field &phi);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bubbly::flow
