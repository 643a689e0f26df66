// The geometric multigrid preconditioner of the pressure equation (flow/src/solver/multigrid.h):
// - as a stationary iteration x += M (b - A x) it converges at a grid-independent rate on a
//   variable-coefficient problem with an odd grid (regular: an outlet on any face; singular:
//   walls only);
// - a grid small enough to be its own coarsest level is solved exactly;
// - on any rank layout the V-cycle is the same operator, bit for bit (run on 1 and 3 ranks),
//   with its small coarse levels held whole by every rank or distributed.
// A is applied here by an independent global-array loop over the same face coefficients.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "bubbly/coupler/decomposition.h"
#include "solver/multigrid.h"

using namespace bubbly;
using flow::GeometricMultigrid;

namespace {

struct Problem {
  std::array<int, 3> n{};
  std::array<bool, 3> periodic{};
  int outlet_axis = -1, outlet_side = 0;  // a Dirichlet face (phi = 0), or none: singular
};

// coefficient of the low d-face of cell c (c[d] may be n[d]: the high boundary face)
double face_weight(const Problem &p, int d, const std::array<int, 3> &c) {
  const std::size_t dd = std::size_t(d);
  if (p.periodic[dd] && p.n[dd] == 1) return 0.0;
  std::array<int, 3> at = c;  // a periodic axis: the face at n is the one at 0
  if (p.periodic[dd]) at[dd] %= p.n[dd];
  const double value =
      0.65 + 0.35 * std::sin(0.3 * at[0] + 0.2 * at[1] + 0.1 * d) * std::cos(0.25 * at[2]);
  const bool boundary = !p.periodic[dd] && (c[dd] == 0 || c[dd] == p.n[dd]);
  if (!boundary) return value;
  const int side = c[dd] == 0 ? 0 : 1;
  return d == p.outlet_axis && side == p.outlet_side ? 2.0 * value : 0.0;
}

std::int64_t linear(const Problem &p, int i, int j, int k) {
  return i + std::int64_t(p.n[0]) * (j + std::int64_t(p.n[1]) * k);
}

std::unique_ptr<GeometricMultigrid> make(
    const Problem &p, MPI_Comm comm, const std::vector<coupler::IndexBox> &boxes,
    std::int64_t redundant_cells = GeometricMultigrid::kRedundantCells) {
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  auto mg = std::make_unique<GeometricMultigrid>(comm, boxes, p.n, p.periodic, p.outlet_axis < 0, 2,
                                                 redundant_cells);
  for (int d = 0; d < 3; ++d) {
    coupler::IndexBox faces = boxes[std::size_t(rank)];
    if (!p.periodic[std::size_t(d)] && faces.hi[d] == p.n[std::size_t(d)]) faces.hi[d] += 1;
    coupler::for_each_cell(faces, [&](int i, int j, int k) {
      mg->weight(d)(i, j, k) = face_weight(p, d, {i, j, k});
    });
  }
  mg->update();
  return mg;
}

// y = A x on the whole grid (one rank)
std::vector<double> apply_a(const Problem &p, const std::vector<double> &x) {
  std::vector<double> y(x.size(), 0.0);
  coupler::IndexBox all;
  all.hi = p.n;
  coupler::for_each_cell(all, [&](int i, int j, int k) {
    const std::array<int, 3> c{i, j, k};
    double sum = 0;
    for (int d = 0; d < 3; ++d)
      for (int side = 0; side < 2; ++side) {
        std::array<int, 3> face = c, nb = c;
        face[std::size_t(d)] += side;
        nb[std::size_t(d)] += side == 0 ? -1 : 1;
        const double w = face_weight(p, d, face);
        double xn = 0;  // beyond a wall or an outlet: 0
        const int m = p.n[std::size_t(d)];
        if (nb[std::size_t(d)] < 0 || nb[std::size_t(d)] >= m) {
          if (p.periodic[std::size_t(d)]) {
            nb[std::size_t(d)] = (nb[std::size_t(d)] + m) % m;
            xn = x[std::size_t(linear(p, nb[0], nb[1], nb[2]))];
          }
        } else {
          xn = x[std::size_t(linear(p, nb[0], nb[1], nb[2]))];
        }
        sum += w * (x[std::size_t(linear(p, i, j, k))] - xn);
      }
    y[std::size_t(linear(p, i, j, k))] = sum;
  });
  return y;
}

double norm(const std::vector<double> &v) {
  double s = 0;
  for (double a : v) s += a * a;
  return std::sqrt(s);
}

void remove_mean(std::vector<double> &v) {
  double m = 0;
  for (double a : v) m += a;
  m /= double(v.size());
  for (double &a : v) a -= m;
}

std::vector<double> right_side(const Problem &p, bool zero_mean) {
  std::vector<double> b(std::size_t(p.n[0]) * std::size_t(p.n[1]) * std::size_t(p.n[2]));
  for (std::size_t q = 0; q < b.size(); ++q) b[q] = std::sin(0.37 * double(q)) + 0.2;
  if (zero_mean) remove_mean(b);
  return b;
}

// mean residual reduction per cycle of x += M (b - A x) over the cycles 5..15
double convergence_factor(const Problem &p) {
  coupler::IndexBox all;
  all.hi = p.n;
  auto mg = make(p, MPI_COMM_SELF, {all});
  const bool singular = p.outlet_axis < 0;
  const std::vector<double> b = right_side(p, singular);
  std::vector<double> x(b.size(), 0.0), r = b, e(b.size());
  double r5 = 0, r15 = 0;
  for (int cycle = 1; cycle <= 15; ++cycle) {
    mg->apply(r.data(), e.data());
    for (std::size_t q = 0; q < x.size(); ++q) x[q] += e[q];
    if (singular) remove_mean(x);
    const std::vector<double> ax = apply_a(p, x);
    for (std::size_t q = 0; q < x.size(); ++q) r[q] = b[q] - ax[q];
    if (cycle == 5) r5 = norm(r);
    if (cycle == 15) r15 = norm(r);
  }
  const double factor = std::pow(r15 / r5, 0.1);
  std::printf("%dx%dx%d, %d levels, %s: residual reduction per V-cycle %.3f\n", p.n[0], p.n[1],
              p.n[2], mg->levels(), singular ? "walls only (singular)" : "outlet", factor);
  return factor;
}

// an outlet on each face in turn: the one-child end cells of the odd axes sit at the high
// faces (before the coarse weights used the true centre distances, 1.9 per cycle there)
TEST(Multigrid, ConvergesOnAnOddGridWithAnOutletOnAnyFace) {
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      Problem p;
      p.n = {41, 24, 19};
      p.outlet_axis = axis;
      p.outlet_side = side;
      std::printf("outlet on axis %d, side %d: ", axis, side);
      EXPECT_LT(convergence_factor(p), 0.25);
    }
}

TEST(Multigrid, ConvergesOnTheSingularProblemWithWallsOnly) {
  Problem p;
  p.n = {30, 30, 45};
  EXPECT_LT(convergence_factor(p), 0.2);
}

TEST(Multigrid, RateDoesNotDegradeWithTheGrid) {
  Problem coarse, fine;
  coarse.n = {16, 16, 16};
  fine.n = {64, 64, 64};
  coarse.outlet_axis = fine.outlet_axis = 0;
  const double fc = convergence_factor(coarse), ff = convergence_factor(fine);
  EXPECT_LT(ff, fc + 0.05);
}

TEST(Multigrid, SmallGridIsSolvedExactly) {
  Problem p;
  p.n = {6, 5, 4};
  p.periodic = {true, false, false};
  p.outlet_axis = 1;
  coupler::IndexBox all;
  all.hi = p.n;
  auto mg = make(p, MPI_COMM_SELF, {all});
  ASSERT_EQ(mg->levels(), 1);
  const std::vector<double> b = right_side(p, false);
  std::vector<double> x(b.size());
  mg->apply(b.data(), x.data());
  const std::vector<double> ax = apply_a(p, x);
  std::vector<double> r(b.size());
  for (std::size_t q = 0; q < b.size(); ++q) r[q] = b[q] - ax[q];
  EXPECT_LT(norm(r) / norm(b), 1e-13);
}

// The V-cycle on the world communicator (ranks by Algorithm A.1, uneven boxes) gives bit for bit
// what one rank gives: a periodic axis, an odd grid, an outlet, and the singular problem; every
// coarse level held whole by every rank from the first coarse one (21 x 14 x 37), from the
// second (40 x 34 x 51), or none (redundant cells 0).
TEST(Multigrid, SameOperatorOnEveryRankLayout) {
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  struct Layout {
    std::array<int, 3> n;
    std::int64_t redundant_cells;
  };
  for (const Layout &g :
       {Layout{{21, 14, 37}, GeometricMultigrid::kRedundantCells},
        Layout{{40, 34, 51}, GeometricMultigrid::kRedundantCells}, Layout{{21, 14, 37}, 0}}) {
    for (int outlet : {-1, 2}) {
      Problem p;
      p.n = g.n;
      p.periodic = {true, false, false};
      p.outlet_axis = outlet;
      const auto boxes = coupler::decompose_a1(p.n, size);
      auto mg = make(p, MPI_COMM_WORLD, boxes, g.redundant_cells);
      const std::vector<double> b = right_side(p, outlet < 0);
      const auto &own = boxes[std::size_t(rank)];
      std::vector<double> in, out(std::size_t(own.cells()));
      coupler::for_each_cell(
          own, [&](int i, int j, int k) { in.push_back(b[std::size_t(linear(p, i, j, k))]); });
      mg->apply(in.data(), out.data());
      // gather into global order on rank 0, and compare with the one-rank cycle there
      std::vector<int> counts, displs;
      int at = 0;
      for (const auto &bx : boxes) {
        counts.push_back(int(bx.cells()));
        displs.push_back(at);
        at += int(bx.cells());
      }
      std::vector<double> all(static_cast<std::size_t>(at));
      MPI_Gatherv(out.data(), int(out.size()), MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                  MPI_DOUBLE, 0, MPI_COMM_WORLD);
      if (rank != 0) continue;
      coupler::IndexBox whole;
      whole.hi = p.n;
      auto one = make(p, MPI_COMM_SELF, {whole});
      std::vector<double> ref(b.size());
      one->apply(b.data(), ref.data());
      std::size_t q = 0, differ = 0;
      for (const auto &bx : boxes)
        coupler::for_each_cell(bx, [&](int i, int j, int k) {
          if (all[q++] != ref[std::size_t(linear(p, i, j, k))]) ++differ;
        });
      std::printf(
          "%d rank(s), %dx%dx%d, %s, %d levels (%d held whole): %zu of %zu values differ "
          "from one rank\n",
          size, p.n[0], p.n[1], p.n[2], outlet < 0 ? "singular" : "outlet", one->levels(),
          mg->redundant_levels(), differ, ref.size());
      if (size > 1 && g.redundant_cells > 0) {
        EXPECT_GT(mg->redundant_levels(), 0);
      }
      if (g.redundant_cells == 0) {
        EXPECT_EQ(mg->redundant_levels(), 0);
      }
      EXPECT_EQ(differ, 0u);
    }
  }
}

}  // namespace
