#include "solver/pressure_solver.h"

#include "solver/trilinos.h"

#include <MueLu_CreateTpetraPreconditioner.hpp>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "grid/boundary.h"
#include "grid/halo.h"
#include "solver/multigrid.h"

namespace bubbly::flow {

// AMG preconditioner followed by removal of the constant: on the singular Neumann/periodic
// operator it keeps CG's search directions in the range, where p^T A p > 0. (With an outlet
// the operator is regular and the AMG preconditioner is used as it is.)
class ProjectedPreconditioner : public Operator {
 public:
  ProjectedPreconditioner(Teuchos::RCP<Operator> inner, Teuchos::RCP<Vector> ones)
      : inner_(std::move(inner)), ones_(std::move(ones)) {}
  Teuchos::RCP<const Map> getDomainMap() const override { return inner_->getDomainMap(); }
  Teuchos::RCP<const Map> getRangeMap() const override { return inner_->getRangeMap(); }
  void apply(const Vector &x, Vector &y, Teuchos::ETransp mode = Teuchos::NO_TRANS,
             SC alpha = Teuchos::ScalarTraits<SC>::one(),
             SC beta = Teuchos::ScalarTraits<SC>::zero()) const override {
    inner_->apply(x, y, mode, alpha, beta);
    Teuchos::Array<SC> sum(y.getNumVectors());
    y.dot(*ones_, sum());
    for (std::size_t v = 0; v < y.getNumVectors(); ++v)
      y.getVectorNonConst(v)->update(-sum[v] / double(y.getGlobalLength()), *ones_, 1.0);
  }

 private:
  Teuchos::RCP<Operator> inner_;
  Teuchos::RCP<Vector> ones_;
};

// The geometric multigrid V-cycle as a Tpetra operator: Y = alpha M X + beta Y.
class MultigridPreconditioner : public Operator {
 public:
  MultigridPreconditioner(GeometricMultigrid &mg, Teuchos::RCP<const Map> map)
      : mg_(mg), map_(std::move(map)) {}
  Teuchos::RCP<const Map> getDomainMap() const override { return map_; }
  Teuchos::RCP<const Map> getRangeMap() const override { return map_; }
  void apply(const Vector &x, Vector &y,
             Teuchos::ETransp /*mode: M is symmetric*/ = Teuchos::NO_TRANS,
             SC alpha = Teuchos::ScalarTraits<SC>::one(),
             SC beta = Teuchos::ScalarTraits<SC>::zero()) const override {
    const std::size_t n = x.getLocalLength();
    out_.resize(n);
    for (std::size_t v = 0; v < x.getNumVectors(); ++v) {
      auto in = x.getData(v);
      mg_.apply(in.getRawPtr(), out_.data());
      auto yv = y.getDataNonConst(v);
      for (std::size_t q = 0; q < n; ++q)
        yv[q] = beta == 0.0 ? alpha * out_[q] : alpha * out_[q] + beta * yv[q];
    }
  }

 private:
  GeometricMultigrid &mg_;
  Teuchos::RCP<const Map> map_;
  mutable std::vector<double> out_;
};

struct PressureSolver::Impl {
  IndexBox owned;
  GO offset = 0;
  Field ids;  // global row ids of owned and halo cells
  Boundaries bc;
  std::array<int, 3> cells{};
  std::array<double, 3> inv_h2{};
  Teuchos::ParameterList amg;
  Teuchos::RCP<Matrix> A;
  Teuchos::RCP<Vector> x, b;
  Teuchos::RCP<MueLu::TpetraOperator<SC, LO, GO>> M;

  // Row of -div(eps_f grad) at cell (i, j, k): eps_f / h^2 per open face, zero flux at walls.
  Teuchos::RCP<Vector> ones;
  // no outlet: the operator is singular (all-Neumann/periodic), its null space the constants
  bool singular = true;
  void remove_mean(Vector &v) const {
    if (!singular) return;
    Teuchos::Array<SC> sum(1);
    v.dot(*ones, sum());
    v.update(-sum[0] / double(v.getGlobalLength()), *ones, 1.0);
  }
  // With `w` (SIMPLE) the face weights are given: w[d](i, j, k) on the low d-face of cell
  // (i, j, k), halo faces included; otherwise they are the face average of eps.
  // Coefficient of the low d-face of cell f (f[d] = cells[d]: the high boundary face), the
  // weight w / h^2 of that face in the rows of both cells: w is the given face weight or the
  // face average of eps. A wall or inflow face has none (zero normal gradient); an outlet face
  // 2 w / h^2, with phi = 0 on the boundary plane half a cell away (eps there the cell's own).
  double face_weight(int d, const std::array<int, 3> &f, const Field &eps,
                     const std::array<const Field *, 3> *w) const {
    const std::size_t dd = std::size_t(d);
    if (bc.periodic(d)) {
      if (cells[dd] == 1) return 0.0;  // a single periodic layer: no coupling
    } else if (f[dd] == 0 || f[dd] == cells[dd]) {
      const std::size_t ta = d == 0 ? 1 : 0, tb = d == 2 ? 1 : 2;
      if (bc.at(d, f[dd] == 0 ? 0 : 1, f[ta], f[tb]).type != BoundaryType::outlet) return 0.0;
      std::array<int, 3> inside = f;
      if (f[dd] > 0) inside[dd] -= 1;
      return 2.0 * (w ? (*(*w)[dd])(f[0], f[1], f[2]) : eps(inside[0], inside[1], inside[2])) *
             inv_h2[dd];
    }
    std::array<int, 3> below = f;
    below[dd] -= 1;
    return (w ? (*(*w)[dd])(f[0], f[1], f[2])
              : 0.5 * (eps(below[0], below[1], below[2]) + eps(f[0], f[1], f[2]))) *
           inv_h2[dd];
  }
  // Row of -div(w grad) at cell (i, j, k): the face weights on the diagonal, minus each on the
  // neighbour's column across an open face.
  int row(int i, int j, int k, const Field &eps, GO *cols, SC *vals,
          const std::array<const Field *, 3> *w = nullptr) const {
    int n = 0;
    double diag = 0;
    const std::array<int, 3> c{i, j, k};
    for (int d = 0; d < 3; ++d)
      for (int s : {-1, 1}) {
        std::array<int, 3> nb = c, f = c;  // the neighbour and the face between them
        nb[std::size_t(d)] += s;
        if (s > 0) f[std::size_t(d)] += 1;
        const double wt = face_weight(d, f, eps, w);
        diag += wt;
        const bool outside = nb[std::size_t(d)] < 0 || nb[std::size_t(d)] >= cells[std::size_t(d)];
        // a boundary face, or a single periodic layer: no neighbour column
        if (bc.periodic(d) ? cells[std::size_t(d)] == 1 : outside) continue;
        cols[n] = GO(ids(nb[0], nb[1], nb[2]));
        vals[n] = -wt;
        ++n;
      }
    const GO r = offset + GO(owned.offset(i, j, k));
    cols[n] = r;
    vals[n] = diag;
    return n + 1;
  }
  // Fills every owned row (first time: the graph too) and completes the matrix.
  void assemble(const Field &eps, bool insert, const std::array<const Field *, 3> *w = nullptr) {
    coupler::for_each_cell(owned, [&](int i, int j, int k) {
      GO cols[7];
      SC vals[7];
      const int n = row(i, j, k, eps, cols, vals, w);
      const Teuchos::ArrayView<const GO> c(cols, n);
      const Teuchos::ArrayView<const SC> v(vals, n);
      if (insert)
        A->insertGlobalValues(cols[n - 1], c, v);
      else
        A->replaceGlobalValues(cols[n - 1], c, v);
    });
    A->fillComplete();
  }
  // The multigrid's fine face weights, the same coefficients row() puts in the matrix: the
  // low d-face of every owned cell and the boundary face beyond a high wall.
  std::unique_ptr<GeometricMultigrid> gmg;
  void set_multigrid_weights(const Field &eps, const std::array<const Field *, 3> *w) {
    for (int d = 0; d < 3; ++d) {
      const std::size_t dd = std::size_t(d);
      Field &out = gmg->weight(d);
      IndexBox faces = owned;
      if (!bc.periodic(d) && faces.hi[d] == cells[dd]) faces.hi[d] += 1;
      coupler::for_each_cell(faces, [&](int i, int j, int k) {
        out(i, j, k) = face_weight(d, {i, j, k}, eps, w);
      });
    }
    gmg->update();
  }
  void refresh_preconditioner(const Field &eps, const std::array<const Field *, 3> *w = nullptr) {
    if (gmg)
      set_multigrid_weights(eps, w);
    else
      MueLu::ReuseTpetraPreconditioner(A, *M);  // same aggregates, new operators
  }
  Teuchos::RCP<Belos::SolverManager<SC, Vector, Operator>> solver;
  Teuchos::RCP<Belos::LinearProblem<SC, Vector, Operator>> problem;

  // CG preconditioned by the multigrid on plain arrays (the default solver): the V-cycle's own
  // operator for A p, the dot products fused into the passes that make their vectors, one
  // reduction per product. The same iteration as Belos's CG with the projected
  // preconditioner (z = M r less its mean when the operator is singular) and the same stop,
  // |r| <= tolerance |r_0|; Belos's vector and matrix passes were a quarter of the solve.
  bool native = false;
  MPI_Comm comm = MPI_COMM_NULL;
  double total = 0;  // cells of the grid
  double tolerance = 0;
  int max_iterations = 0;
  std::vector<double> vx, vb, vr, vz, vp, vq;
  SolveReport native_cg(const Field &rhs, Field &phi);
};

SolveReport PressureSolver::Impl::native_cg(const Field &rhs, Field &phi) {
  const std::size_t n = std::size_t(owned.cells());
  for (auto *v : {&vx, &vb, &vr, &vz, &vp, &vq}) v->resize(n);
  std::size_t q = 0;
  coupler::for_each_cell(owned, [&](int i, int j, int k) {
    vb[q] = -rhs(i, j, k);
    vx[q] = phi(i, j, k);
    ++q;
  });
  auto reduce = [&](double *v, int count) {
    MPI_Allreduce(MPI_IN_PLACE, v, count, MPI_DOUBLE, MPI_SUM, comm);
  };
  if (singular) {  // a compatible right side (see solve())
    double sum = 0;
    for (double v : vb) sum += v;
    reduce(&sum, 1);
    for (double &v : vb) v -= sum / total;
  }
  SolveReport rep;
  auto finish = [&](bool finite) {
    if (!finite) std::fill(vx.begin(), vx.end(), std::numeric_limits<double>::quiet_NaN());
    if (singular && finite) {  // without an outlet the pressure level is arbitrary: zero mean
      double sum = 0;
      for (double v : vx) sum += v;
      reduce(&sum, 1);
      for (double &v : vx) v -= sum / total;
    }
    std::size_t c = 0;
    coupler::for_each_cell(owned, [&](int i, int j, int k) { phi(i, j, k) = vx[c++]; });
    return rep;
  };
  gmg->multiply(vx.data(), vq.data());
  double rr = 0;
  for (std::size_t c = 0; c < n; ++c) {
    vr[c] = vb[c] - vq[c];
    rr += vr[c] * vr[c];
  }
  reduce(&rr, 1);
  const double r0 = std::sqrt(rr);
  if (!std::isfinite(r0)) {
    rep.residual = std::numeric_limits<double>::quiet_NaN();
    return finish(false);
  }
  if (r0 == 0) {
    rep.converged = true;
    return finish(true);
  }
  // z = M r less its mean (singular), and r . z: one reduction of (sum z, r . z, sum r)
  auto precondition = [&](double &rz) {
    gmg->apply(vr.data(), vz.data());
    double s[3] = {0, 0, 0};
    for (std::size_t c = 0; c < n; ++c) {
      s[0] += vz[c];
      s[1] += vr[c] * vz[c];
      s[2] += vr[c];
    }
    reduce(s, 3);
    const double mean = singular ? s[0] / total : 0.0;
    rz = s[1] - mean * s[2];
    return mean;
  };
  double rz = 0;
  double mean = precondition(rz);
  for (std::size_t c = 0; c < n; ++c) vp[c] = vz[c] - mean;
  rep.residual = 1.0;
  while (rep.iterations < max_iterations) {
    double pq = gmg->multiply(vp.data(), vq.data());
    reduce(&pq, 1);
    if (!std::isfinite(pq)) {
      rep.residual = std::numeric_limits<double>::quiet_NaN();
      return finish(false);
    }
    if (!(pq > 0)) break;  // no direction left (round-off): x as it is, not converged
    const double alpha = rz / pq;
    rr = 0;
    for (std::size_t c = 0; c < n; ++c) {
      vx[c] += alpha * vp[c];
      vr[c] -= alpha * vq[c];
      rr += vr[c] * vr[c];
    }
    reduce(&rr, 1);
    ++rep.iterations;
    rep.residual = std::sqrt(rr) / r0;
    if (!std::isfinite(rep.residual)) {
      rep.residual = std::numeric_limits<double>::quiet_NaN();
      return finish(false);
    }
    if (rep.residual <= tolerance) {
      rep.converged = true;
      break;
    }
    double rz_new = 0;
    mean = precondition(rz_new);
    const double beta = rz_new / rz;
    rz = rz_new;
    for (std::size_t c = 0; c < n; ++c) vp[c] = (vz[c] - mean) + beta * vp[c];
  }
  return finish(true);
}

PressureSolver::PressureSolver(MPI_Comm comm, HaloExchange &halo, const Boundaries &bc,
                               const std::array<int, 3> &cells,
                               const std::array<double, 3> &spacing,
                               const std::vector<IndexBox> &boxes, double tolerance,
                               int max_iterations, const std::string &preconditioner,
                               const std::string &method)
    : impl_(std::make_unique<Impl>()) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  auto &m = *impl_;
  m.owned = boxes[std::size_t(rank)];
  GO offset = 0;
  for (int r = 0; r < rank; ++r) offset += GO(boxes[std::size_t(r)].cells());
  GO total = 0;
  for (const auto &b : boxes) total += GO(b.cells());

  // global ids of owned and halo cells: fill owned, exchange, read neighbours from the halo
  Field ids(halo.layout(), -1.0);
  coupler::for_each_cell(m.owned, [&](int i, int j, int k) {
    ids(i, j, k) = double(offset + GO(m.owned.offset(i, j, k)));
  });
  halo.exchange({&ids});

  m.bc = bc;
  m.singular = !bc.any_outlet();
  m.cells = cells;
  m.offset = offset;
  m.inv_h2 = {1 / (spacing[0] * spacing[0]), 1 / (spacing[1] * spacing[1]),
              1 / (spacing[2] * spacing[2])};
  m.ids = std::move(ids);
  auto tcomm = Teuchos::rcp(new Teuchos::MpiComm<int>(comm));
  auto map =
      Teuchos::rcp(new Map(Tpetra::global_size_t(total), std::size_t(m.owned.cells()), 0, tcomm));
  m.A = Teuchos::rcp(new Matrix(map, 7));
  const Field unit(halo.layout(), 1.0);
  m.assemble(unit, /*insert=*/true);
  m.x = Teuchos::rcp(new Vector(map, 1));
  m.b = Teuchos::rcp(new Vector(map, 1));
  m.ones = Teuchos::rcp(new Vector(map, 1));
  m.ones->putScalar(1.0);

  Teuchos::RCP<Operator> prec;
  if (preconditioner == "multigrid") {
    const std::array<bool, 3> periodic{bc.periodic(0), bc.periodic(1), bc.periodic(2)};
    m.gmg = std::make_unique<GeometricMultigrid>(comm, boxes, cells, periodic, m.singular);
    m.set_multigrid_weights(unit, nullptr);
    prec = Teuchos::rcp(new MultigridPreconditioner(*m.gmg, map));
  } else {
    // Smoothed-aggregation AMG with Chebyshev smoothing: a polynomial in A, so the smoother is
    // the same on any rank count (Gauss-Seidel would be block-Jacobi across ranks). A small
    // coarse level relaxed by symmetric Gauss-Seidel: MueLu's default direct coarse solve did
    // not converge on 2 ranks here (DESIGN.md). Degree 2: on the 64^3 cavity degree 1/2/3 took
    // 17/13/10 CG iterations, 2.7/2.9/3.2 s.
    Teuchos::ParameterList &mp = m.amg;
    mp.set("verbosity", "none");
    mp.set("multigrid algorithm", "sa");
    mp.set("smoother: type", "CHEBYSHEV");
    mp.sublist("smoother: params").set("chebyshev: degree", 2);
    mp.set("coarse: type", "RELAXATION");
    mp.sublist("coarse: params").set("relaxation: type", "Symmetric Gauss-Seidel");
    mp.sublist("coarse: params").set("relaxation: sweeps", 4);
    mp.set("coarse: max size", 50);
    mp.set("aggregation: type", "uncoupled");
    Teuchos::RCP<Operator> Aop = m.A;
    m.M = MueLu::CreateTpetraPreconditioner(Aop, mp);
    prec = m.M;
  }
  m.native = preconditioner == "multigrid" && method == "cg";
  m.comm = comm;
  m.total = double(total);
  m.tolerance = tolerance;
  m.max_iterations = max_iterations;
  m.problem = Teuchos::rcp(new Belos::LinearProblem<SC, Vector, Operator>(m.A, m.x, m.b));
  // Outlet rows only gain diagonal (2 eps_f / h^2 for the face at the outlet), so the matrix
  // stays a symmetric M-matrix with constant-like near null space for smoothed aggregation.
  if (m.singular)
    m.problem->setRightPrec(Teuchos::rcp(new ProjectedPreconditioner(prec, m.ones)));
  else
    m.problem->setRightPrec(prec);
  auto params = Teuchos::rcp(new Teuchos::ParameterList);
  params->set("Convergence Tolerance", tolerance);
  params->set("Maximum Iterations", max_iterations);
  Belos::SolverFactory<SC, Vector, Operator> factory;
  // CG for the symmetric operator; GMRES (restarted, 50 vectors) as the robust alternative
  if (method == "gmres") params->set("Num Blocks", 50);
  m.solver = factory.create(method == "gmres" ? "GMRES" : "CG", params);
}

PressureSolver::~PressureSolver() = default;

// The native CG solves with the multigrid's own operator, never with A: only the multigrid's
// weights are refreshed then (Tpetra's refill and fillComplete cost more than the solve when the
// weights change every flow step, [coupling] gas_flux = "implicit").
void PressureSolver::set_liquid_fraction(const Field &eps) {
  auto &m = *impl_;
  if (!m.native) {
    m.A->resumeFill();
    m.assemble(eps, /*insert=*/false);
  }
  m.refresh_preconditioner(eps);
}

void PressureSolver::set_face_weights(const std::array<const Field *, 3> &w) {
  auto &m = *impl_;
  if (!m.native) {
    m.A->resumeFill();
    m.assemble(*w[0], /*insert=*/false, &w);
  }
  m.refresh_preconditioner(*w[0], &w);
}

SolveReport PressureSolver::solve(const Field &rhs, Field &phi) {
  auto &m = *impl_;
  if (m.native) return m.native_cg(rhs, phi);
  {
    auto bv = m.b->getDataNonConst(0);
    auto xv = m.x->getDataNonConst(0);
    coupler::for_each_cell(m.owned, [&](int i, int j, int k) {
      const auto l = m.owned.offset(i, j, k);
      bv[l] = -rhs(i, j, k);
      xv[l] = phi(i, j, k);
    });
  }
  // The Neumann/periodic operator is singular, its null space the constants. Solving it as
  // such (compatible right side, zero-mean solution) converges faster than pinning a cell:
  // 10 instead of 13 CG iterations on the 64^3 cavity, 5 instead of 9 at tolerance 1e-4.
  // An outlet fixes phi on its faces; then nothing is removed.
  m.remove_mean(*m.b);
  m.problem->setProblem(m.x, m.b);
  m.solver->setProblem(m.problem);
  const SolveReport rep = solve_reporting_nan(*m.solver, *m.x);
  m.remove_mean(*m.x);  // without an outlet the pressure level is arbitrary: zero mean
  auto xv = m.x->getData(0);
  coupler::for_each_cell(m.owned,
                         [&](int i, int j, int k) { phi(i, j, k) = xv[m.owned.offset(i, j, k)]; });
  return rep;
}

}  // namespace bubbly::flow
