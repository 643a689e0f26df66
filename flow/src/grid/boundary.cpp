#include "grid/boundary.h"

#include <algorithm>
#include <stdexcept>

namespace bubbly::flow {
namespace {

// Calls f(ghost, source...) over the halo layers beyond face `side` of axis d; for each
// position in the other two axes of the padded box, `g(layer)` maps a ghost layer to indices.
template <class F>
void for_each_ghost_plane(const Padded &p, int d, int side, int n, F &&f) {
  const int a = (d + 1) % 3, b = (d + 2) % 3;
  for (int m = 0; m < p.halo; ++m) {
    // ghost layer index along d (cell numbering): low side -1-m, high side n+m
    const int g = side == 0 ? -1 - m : n + m;
    if (g < p.box.lo[d] || g >= p.box.hi[d]) continue;
    for (int y = p.box.lo[b]; y < p.box.hi[b]; ++y)
      for (int x = p.box.lo[a]; x < p.box.hi[a]; ++x) {
        std::array<int, 3> idx{};
        idx[std::size_t(d)] = g;
        idx[std::size_t(a)] = x;
        idx[std::size_t(b)] = y;
        f(idx, m);
      }
  }
}

// A tangential index of the padded box mapped onto the face: periodic images wrap, ghosts
// beyond a bounded edge take the boundary cell next to them.
int onto_face(int t, int n, bool periodic) {
  if (periodic) return ((t % n) + n) % n;
  return std::clamp(t, 0, n - 1);
}

// The boundary at the node `idx` of component `comp` (comp == d or a scalar: a boundary cell;
// a tangential component sits on the edge between two boundary cells, and is an outlet node
// only when both are outlet cells).
BoundarySpot spot_at(const Boundaries &bc, int d, int side, int comp, const std::array<int, 3> &idx,
                     const std::array<int, 3> &cells) {
  const Boundary &face = bc.face[std::size_t(d)][std::size_t(side)];
  if (face.patches.empty())  // one type over the whole face (what the lookup below returns)
    return {face.type, face.type == BoundaryType::outlet ? face.pressure : 0.0};
  const int a = d == 0 ? 1 : 0, b = d == 2 ? 1 : 2;  // the face's axes, ascending
  auto cell = [&](int ta, int tb) {
    return bc.at(d, side, onto_face(ta, cells[std::size_t(a)], bc.periodic(a)),
                 onto_face(tb, cells[std::size_t(b)], bc.periodic(b)));
  };
  const int ta = idx[std::size_t(a)], tb = idx[std::size_t(b)];
  BoundarySpot s = cell(ta, tb);
  if (comp == a || comp == b) {
    const BoundarySpot other = comp == a ? cell(ta - 1, tb) : cell(ta, tb - 1);
    if (s.type == BoundaryType::outlet) s = other;
  }
  return s;
}

// Calls f(idx) for every position of the padded box in the two axes across d (idx[d] = 0).
template <class F>
void for_each_across(const Padded &p, int d, F &&f) {
  const int a = (d + 1) % 3, b = (d + 2) % 3;
  for (int y = p.box.lo[b]; y < p.box.hi[b]; ++y)
    for (int x = p.box.lo[a]; x < p.box.hi[a]; ++x) {
      std::array<int, 3> idx{};
      idx[std::size_t(a)] = x;
      idx[std::size_t(b)] = y;
      f(idx);
    }
}

// The ghost-cell rules, written as a sequence of assignments emit(ghost, source, op, value)
// (offsets into the padded box) that GhostPlan records to replay. The order matters: edge and
// corner ghosts read ghosts set before them.
template <class Emit>
void velocity_rules(const Padded &p, int comp, const Boundaries &bc,
                    const std::array<int, 3> &cells, Emit &&emit) {
  auto inside = [&](int d, int i) { return i >= p.box.lo[d] && i < p.box.hi[d]; };
  auto at = [&](const std::array<int, 3> &i) { return std::ptrdiff_t(p.index(i[0], i[1], i[2])); };
  for (int d = 0; d < 3; ++d) {
    if (bc.periodic(d)) continue;
    const int n = cells[std::size_t(d)];
    for (int side = 0; side < 2; ++side) {
      const Boundary &b = bc.face[std::size_t(d)][std::size_t(side)];
      if (comp == d) {
        // normal component: the face on the boundary plane carries the boundary's normal
        // velocity (0 at walls); ghosts mirror the interior about it; at an outlet the face is
        // an unknown and the ghosts copy it (zero normal gradient)
        const int plane = side == 0 ? 0 : n;
        for_each_across(p, d, [&](std::array<int, 3> idx) {
          idx[std::size_t(d)] = plane;
          const BoundarySpot s = spot_at(bc, d, side, comp, idx, cells);
          const bool open = s.type == BoundaryType::outlet;
          const bool on_plane = inside(d, plane);
          double value = 0;  // the plane's value, when it is known here
          if (on_plane && !open) {
            value = s.type == BoundaryType::inflow ? inflow_velocity(bc, d, side, comp, idx, cells)
                                                   : 0.0;
            emit(at(idx), at(idx), GhostOp::set, value);
          }
          for (int m = 1; m <= p.halo; ++m) {
            std::array<int, 3> ghost = idx, mirror = idx;
            ghost[std::size_t(d)] = side == 0 ? -m : n + m;
            mirror[std::size_t(d)] = side == 0 ? m : n - m;
            if (!inside(d, ghost[std::size_t(d)])) continue;
            if (open) {
              // the plane is in the box when a ghost is; liquid coming back in through an outlet
              // brings no momentum of its own (a backflow guard: copying the face's value let the
              // inflow feed itself under the explicit scheme and grow without bound)
              if (on_plane)
                emit(at(ghost), at(idx), side == 0 ? GhostOp::outlet_low : GhostOp::outlet_high,
                     0.0);
              else
                emit(at(ghost), at(ghost), GhostOp::set, 0.0);
            } else if (inside(d, mirror[std::size_t(d)])) {
              emit(at(ghost), at(mirror), GhostOp::reflect, 2.0 * value);
            }
          }
        });
      } else {
        const double vw = b.velocity[std::size_t(comp)];
        for_each_ghost_plane(p, d, side, n, [&](std::array<int, 3> idx, int m) {
          std::array<int, 3> s = idx;
          s[std::size_t(d)] = side == 0 ? m : n - 1 - m;
          if (!inside(d, s[std::size_t(d)])) return;
          const BoundaryType t = spot_at(bc, d, side, comp, idx, cells).type;
          if (t == BoundaryType::wall)
            emit(at(idx), at(s), GhostOp::reflect, 2.0 * vw);
          else if (t == BoundaryType::inflow)
            emit(at(idx), at(s), GhostOp::reflect,
                 2.0 * inflow_velocity(bc, d, side, comp, idx, cells));
          else if (t == BoundaryType::outlet && b.type != BoundaryType::outlet)
            // an outlet patch in a wall (the seed's slits): the liquid crosses the slit along
            // its normal, the tangential velocity is zero on its plane. Zero gradient there
            // lets liquid that comes back in carry the interior's tangential velocity, which
            // grows without bound under the explicit scheme (measured on the T1 column)
            emit(at(idx), at(s), GhostOp::negate, 0.0);
          else
            emit(at(idx), at(s), GhostOp::copy, 0.0);  // free-slip, whole-face outlets
        });
      }
    }
  }
}

template <class Emit>
void scalar_rules(const Padded &p, const Boundaries &bc, const std::array<int, 3> &cells,
                  AtOutlet outlet, Emit &&emit) {
  for (int d = 0; d < 3; ++d) {
    if (bc.periodic(d)) continue;
    const int n = cells[std::size_t(d)];
    const std::ptrdiff_t sd = p.stride(d);
    for (int side = 0; side < 2; ++side) {
      const bool open = outlet != AtOutlet::zero_gradient && bc.has_outlet(d, side);
      for_each_ghost_plane(p, d, side, n, [&](std::array<int, 3> idx, int m) {
        const int src = side == 0 ? m : n - 1 - m;  // the mirrored cell along d
        if (src < p.box.lo[d] || src >= p.box.hi[d]) return;
        const std::ptrdiff_t o = std::ptrdiff_t(p.index(idx[0], idx[1], idx[2]));
        const std::ptrdiff_t from = o + (src - idx[std::size_t(d)]) * sd;
        const BoundarySpot at =
            open ? spot_at(bc, d, side, d, idx, cells) : BoundarySpot{BoundaryType::wall, 0.0};
        if (at.type != BoundaryType::outlet) {
          emit(o, from, GhostOp::copy, 0.0);
        } else {
          // the value on the boundary plane is p_out (or 0): mirror antisymmetrically about it
          emit(o, from, GhostOp::reflect, outlet == AtOutlet::pressure ? 2.0 * at.pressure : 0.0);
        }
      });
    }
  }
}

// one assignment of the rules
inline void carry_out(double *f, std::ptrdiff_t ghost, std::ptrdiff_t source, GhostOp op,
                      double value) {
  switch (op) {
    case GhostOp::copy:
      f[ghost] = f[source];
      break;
    case GhostOp::negate:
      f[ghost] = -f[source];
      break;
    case GhostOp::reflect:
      f[ghost] = value - f[source];
      break;
    case GhostOp::set:
      f[ghost] = value;
      break;
    case GhostOp::outlet_low:
      f[ghost] = f[source] > 0 ? 0.0 : f[source];
      break;
    case GhostOp::outlet_high:
      f[ghost] = f[source] < 0 ? 0.0 : f[source];
      break;
  }
}

}  // namespace

BoundaryType velocity_ghost_type(const Boundaries &b, int d, int side, int comp,
                                 const std::array<int, 3> &idx, const std::array<int, 3> &cells) {
  return spot_at(b, d, side, comp, idx, cells).type;
}

double inflow_velocity(const Boundaries &bc, int d, int side, int comp,
                       const std::array<int, 3> &idx, const std::array<int, 3> &cells) {
  const Boundary &f = bc.face[std::size_t(d)][std::size_t(side)];
  double v = f.velocity[std::size_t(comp)];
  if (f.profile != InflowProfile::parabolic) return v;
  for (int a = 0; a < 3; ++a) {
    if (a == d || bc.face[std::size_t(a)][0].type != BoundaryType::wall ||
        bc.face[std::size_t(a)][1].type != BoundaryType::wall)
      continue;
    // the component's node: on a face along its own axis, at cell centres across the others
    const double s =
        (idx[std::size_t(a)] + (comp == a ? 0.0 : 0.5)) / double(cells[std::size_t(a)]);
    v *= 6.0 * s * (1.0 - s);
  }
  return v;
}

void GhostPlan::record(std::ptrdiff_t ghost, std::ptrdiff_t source, GhostOp op, double value) {
  steps_.push_back(Step{ghost, source, value, op});
}

GhostPlan GhostPlan::velocity(const Padded &p, int comp, const Boundaries &b,
                              const std::array<int, 3> &cells) {
  GhostPlan plan;
  plan.layout_ = p.box;
  velocity_rules(p, comp, b, cells, [&](auto... step) { plan.record(step...); });
  return plan;
}

GhostPlan GhostPlan::scalar(const Padded &p, const Boundaries &b, const std::array<int, 3> &cells,
                            AtOutlet outlet) {
  GhostPlan plan;
  plan.layout_ = p.box;
  scalar_rules(p, b, cells, outlet, [&](auto... step) { plan.record(step...); });
  return plan;
}

void GhostPlan::apply(Field &f) const {
  const IndexBox &box = f.layout().box;
  if (box.lo != layout_.lo || box.hi != layout_.hi)
    throw std::logic_error("GhostPlan::apply: the field's layout is not the plan's");
  double *data = f.data();
  for (const Step &s : steps_) carry_out(data, s.ghost, s.source, s.op, s.value);
}

}  // namespace bubbly::flow
