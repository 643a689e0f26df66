// The coupling contract: what bubbly-flow and the LAMMPS plugin exchange and the rules both
// sides apply to it, stated once for both (DESIGN.md "Coupler"). The handshake (handshake.h)
// carries and compares what each side states; this file holds what neither needs to state.
#pragma once

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "bubbly/coupler/handshake.h"

namespace bubbly::coupler::contract {

// The deposits every bubble makes into the cells around it (seed eq. 3-5): its gas volume,
// from which the flow forms eps_l, and the force on the liquid phi.
inline const FieldSpec kBubbleVolume{"bubble_volume", 1};
inline const FieldSpec kLiquidForce{"phi", 3};

// The self-test (cases/coupling-selftest) deposits four quantities per atom: (1, id / 2^20, its
// cell's code, v_x).
constexpr int kSelftestDeposits = 4;

// The liquid fields the bubble forces need (fix bubble/forces, seed Table 2), cell-centred.
inline std::vector<FieldSpec> default_fields_out() {
  return {{"u", 3}, {"grad_p", 3}, {"DuDt", 3}, {"vorticity", 3}, {"eps_l", 1}};
}
inline std::vector<FieldSpec> default_fields_in() {
  return {kBubbleVolume, kLiquidForce};
}
// Every field bubbly-flow can send: the defaults and the pressure.
inline std::vector<FieldSpec> flow_fields() {
  auto v = default_fields_out();
  v.push_back({"p", 1});
  return v;
}

// The first component of `field` in a list of fields, -1 when the list does not hold it (with
// that number of components; components < 0: any number).
inline int component_offset(const std::vector<FieldSpec> &fields, const std::string &name,
                            int components = -1) {
  int offset = 0;
  for (const auto &f : fields) {
    if (f.name == name && (components < 0 || f.components == components)) return offset;
    offset += f.components;
  }
  return -1;
}
inline int component_offset(const std::vector<FieldSpec> &fields, const FieldSpec &field) {
  return component_offset(fields, field.name, field.components);
}

// The filter (seed §3.2): a polynomial kernel of half-width n around each bubble spreads its
// deposits and weights its interpolation. By default n = 1.5 x the largest grid spacing; it
// must fit in the coupling halo ([coupling] halo cells of the smallest spacing around each
// LAMMPS sub-domain), and in at most kMaxFilterCells cells (the stencil's fixed size).
constexpr double kFilterWidthSpacings = 1.5;
constexpr int kMaxFilterCells = 15;
inline double default_filter_width(const std::array<double, 3> &spacing) {
  return kFilterWidthSpacings * std::max({spacing[0], spacing[1], spacing[2]});
}
// Empty when a half-width fits the halo, else what is wrong and how to fix it.
std::string filter_misfit(double width, int halo, const std::array<double, 3> &spacing);

}  // namespace bubbly::coupler::contract
