#include "boundary.h"

#include <algorithm>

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

void velocity_component(Field &c, int comp, const Boundaries &bc, const std::array<int, 3> &cells) {
  const Padded &p = c.layout();
  auto inside = [&](int d, int i) { return i >= p.box.lo[d] && i < p.box.hi[d]; };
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
          double value = 0;
          if (inside(d, plane)) {
            if (s.type == BoundaryType::inflow)
              c(idx[0], idx[1], idx[2]) = inflow_velocity(bc, d, side, comp, idx, cells);
            else if (!open)
              c(idx[0], idx[1], idx[2]) = 0.0;
            value = c(idx[0], idx[1], idx[2]);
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
              const bool backflow = side == 0 ? value > 0 : value < 0;
              c(ghost[0], ghost[1], ghost[2]) = backflow ? 0.0 : value;
            } else if (inside(d, mirror[std::size_t(d)])) {
              c(ghost[0], ghost[1], ghost[2]) = 2.0 * value - c(mirror[0], mirror[1], mirror[2]);
            }
          }
        });
      } else {
        const double vw = b.velocity[std::size_t(comp)];
        for_each_ghost_plane(p, d, side, n, [&](std::array<int, 3> idx, int m) {
          std::array<int, 3> s = idx;
          s[std::size_t(d)] = side == 0 ? m : n - 1 - m;
          if (!inside(d, s[std::size_t(d)])) return;
          const double inner = c(s[0], s[1], s[2]);
          const BoundaryType t = spot_at(bc, d, side, comp, idx, cells).type;
          double &g = c(idx[0], idx[1], idx[2]);
          if (t == BoundaryType::wall)
            g = 2.0 * vw - inner;
          else if (t == BoundaryType::inflow)
            g = 2.0 * inflow_velocity(bc, d, side, comp, idx, cells) - inner;
          else if (t == BoundaryType::outlet && b.type != BoundaryType::outlet)
            // an outlet patch in a wall (the seed's slits): the liquid crosses the slit along
            // its normal, the tangential velocity is zero on its plane. Zero gradient there
            // lets liquid that comes back in carry the interior's tangential velocity, which
            // grows without bound under the explicit scheme (measured on the T1 column)
            g = -inner;
          else
            g = inner;  // free-slip and whole-face outlets: zero normal gradient
        });
      }
    }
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

void apply_velocity_boundaries(Field &u, Field &v, Field &w, const Boundaries &b,
                               const std::array<int, 3> &cells) {
  velocity_component(u, 0, b, cells);
  velocity_component(v, 1, b, cells);
  velocity_component(w, 2, b, cells);
}

void apply_scalar_boundaries(Field &s, const Boundaries &bc, const std::array<int, 3> &cells,
                             AtOutlet outlet) {
  const Padded &p = s.layout();
  double *data = s.data();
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
        const double inner = data[o + (src - idx[std::size_t(d)]) * sd];
        double &g = data[o];
        g = inner;
        if (!open) return;
        const BoundarySpot at = spot_at(bc, d, side, d, idx, cells);
        if (at.type != BoundaryType::outlet) return;
        // the value on the boundary plane is p_out (or 0): mirror antisymmetrically about it
        g = (outlet == AtOutlet::pressure ? 2.0 * at.pressure : 0.0) - inner;
      });
    }
  }
}

}  // namespace bubbly::flow
