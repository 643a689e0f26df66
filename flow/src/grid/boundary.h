// Boundary conditions on the six faces of the box, applied to the halo layers beyond them.
// Velocity ghosts mirror the interior so that the boundary value sits on the boundary plane:
// normal component u(-m) = 2 V_n - u(m) (the boundary face itself is V_n: 0 at walls, the
// prescribed velocity at an inflow); tangential components t(-1-m) = 2 V_t - t(m) for no-slip
// walls and inflows, t(-1-m) = t(m) for free-slip (zero shear) and outlets. An outlet (a whole
// face, or a patch of a wall such as the slits of seed §5.3) fixes the pressure on the boundary
// plane, p(-1-m) = 2 p_out - p(m), and the normal gradient of the velocity to zero; its normal
// face velocity is an unknown of the projection, set by the pressure correction.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "grid/field.h"

namespace bubbly::flow {

enum class BoundaryType { wall, slip, periodic, inflow, outlet };
enum class InflowProfile { uniform, parabolic };

// A static-pressure outlet on part of a face: the boundary cells [lo, hi) along the face's two
// tangential axes, in ascending axis order (x faces: y, z; y faces: x, z; z faces: x, y).
struct OutletPatch {
  std::array<int, 2> lo{}, hi{};
  double pressure = 0;
};

struct Boundary {
  BoundaryType type = BoundaryType::wall;
  std::array<double, 3> velocity{0, 0, 0};  // wall or inflow velocity, m/s
  // inflow: `parabolic` multiplies the velocity by 6 s (1 - s) across every tangential axis
  // that has no-slip walls on both ends (s in [0, 1] across it), so `velocity` is the mean
  InflowProfile profile = InflowProfile::uniform;
  double pressure = 0;               // a whole-face outlet
  std::vector<OutletPatch> patches;  // outlets on a wall or slip face
};

// What the boundary is at one boundary cell of a face.
struct BoundarySpot {
  BoundaryType type;
  double pressure;
};

struct Boundaries {
  std::array<std::array<Boundary, 2>, 3> face;  // [axis][0 = low, 1 = high]
  bool periodic(int d) const { return face[std::size_t(d)][0].type == BoundaryType::periodic; }
  std::array<bool, 3> periodic_axes() const { return {periodic(0), periodic(1), periodic(2)}; }
  // some boundary cell of face (d, side) is an outlet
  bool has_outlet(int d, int side) const {
    const Boundary &b = face[std::size_t(d)][std::size_t(side)];
    return b.type == BoundaryType::outlet || !b.patches.empty();
  }
  // some face has an outlet: the pressure level is fixed (the Poisson matrix is regular)
  bool any_outlet() const {
    for (int d = 0; d < 3; ++d)
      for (int s = 0; s < 2; ++s)
        if (has_outlet(d, s)) return true;
    return false;
  }
  // the boundary at the cell (t0, t1) of face (d, side), tangential indices in ascending axis
  // order and within the face
  BoundarySpot at(int d, int side, int t0, int t1) const {
    const Boundary &b = face[std::size_t(d)][std::size_t(side)];
    if (b.type == BoundaryType::outlet) return {BoundaryType::outlet, b.pressure};
    for (const auto &p : b.patches)
      if (t0 >= p.lo[0] && t0 < p.hi[0] && t1 >= p.lo[1] && t1 < p.hi[1])
        return {BoundaryType::outlet, p.pressure};
    return {b.type, 0.0};
  }
};

// The boundary type that sets the ghost (or boundary) node `idx` of velocity component `comp`
// beyond face (d, side), by the rule GhostPlan::velocity records: a wall or inflow mirrors
// the tangential components (ghost = 2 V - inner), slip and outlets copy them.
BoundaryType velocity_ghost_type(const Boundaries &b, int d, int side, int comp,
                                 const std::array<int, 3> &idx, const std::array<int, 3> &cells);

// What a cell-centred scalar does at an outlet: keep zero normal gradient like everywhere else
// (liquid fraction), take the outlet pressure (p), or vanish there (the increment phi).
enum class AtOutlet { zero_gradient, pressure, zero };

// What one ghost assignment does: f[ghost] = f[source] (copy), -f[source] (negate),
// value - f[source] (reflect), value (set), or at an outlet f[source] unless that flows back
// in (> 0 through a low face, < 0 through a high one), then 0 (outlet_low, outlet_high).
enum class GhostOp : unsigned char { copy, negate, reflect, set, outlet_low, outlet_high };

// The ghost fill of one field layout, recorded once as a list of assignments and replayed
// without finding each ghost's boundary rule again on every call. velocity(): the boundary
// faces and ghost layers of one staggered velocity component (an outlet's normal face is left
// as it is: the projection solves for it); scalar(): zero normal gradient for a cell-centred
// scalar at non-periodic faces, except at outlets as `outlet` says.
class GhostPlan {
 public:
  GhostPlan() = default;
  static GhostPlan velocity(const Padded &p, int comp, const Boundaries &b,
                            const std::array<int, 3> &cells);
  static GhostPlan scalar(const Padded &p, const Boundaries &b, const std::array<int, 3> &cells,
                          AtOutlet outlet = AtOutlet::zero_gradient);
  void apply(Field &f) const;  // f must have the layout the plan was made for
  std::size_t size() const { return steps_.size(); }

 private:
  struct Step {
    std::ptrdiff_t ghost, source;
    double value;
    GhostOp op;
  };
  std::vector<Step> steps_;
  IndexBox layout_;
  void record(std::ptrdiff_t ghost, std::ptrdiff_t source, GhostOp op, double value);
};

// The inflow velocity component `comp` at face (d, side), at the position of that component's
// ghost or boundary node `idx` (global staggered indices).
double inflow_velocity(const Boundaries &b, int d, int side, int comp,
                       const std::array<int, 3> &idx, const std::array<int, 3> &cells);

}  // namespace bubbly::flow
