// A distributed sparse system A x = b with a fixed graph, refilled in place, solved by Belos
// BiCGStab or GMRES on the Jacobi-scaled rows (a rank-independent preconditioner). The SIMPLE
// momentum equations (seed §3.3.1: 7-point upwind + central diffusion stencil) use it; like
// pressure_solver.cpp it keeps the Trilinos headers in its own translation unit.
#pragma once

#include <mpi.h>

#include <memory>
#include <string>
#include <vector>

#include "solver/pressure_solver.h"

namespace bubbly::flow {

class SparseSystem {
 public:
  // `rows` rows on this rank with global ids first_row .. first_row + rows - 1; `method` is
  // "bicgstab" or "gmres"; at most `max_entries` entries per row.
  SparseSystem(MPI_Comm comm, long long rows, long long first_row, int max_entries,
               const std::string &method, double tolerance, int max_iterations);
  ~SparseSystem();
  // Sets local row r (global columns, duplicates allowed: they add up). The first fill after
  // construction fixes the graph; later fills must use the same columns.
  void set_row(long long r, const long long *cols, const double *vals, int n);
  // Completes the fill: call after every row was set.
  void finish();
  // Solves with x as initial guess (both of length rows); rows are scaled by their diagonal.
  SolveReport solve(const std::vector<double> &b, std::vector<double> &x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bubbly::flow
