// The start-up comparison names both values of every mismatch.
#include <gtest/gtest.h>

#include "bubbly/coupler/handshake.h"

using namespace bubbly::coupler;

namespace {
Handshake flow_side() {
  Handshake h;
  h.program = "bubbly-flow test";
  h.domain_hi = {0.15, 0.15, 0.45};
  h.cells = {30, 30, 90};
  h.dt_flow = 1e-3;
  h.substeps = 20;
  h.fields_out = {{"u", 3}, {"eps_l", 1}};
  h.fields_in = {{"bubble_volume", 1}, {"phi", 3}};
  h.liquid_density = 1000;
  h.liquid_viscosity = 1.002e-3;
  h.gravity = {0, 0, -9.81};
  return h;
}
Handshake particle_side() {
  Handshake h = flow_side();
  h.program = "LAMMPS test";
  h.cells = {0, 0, 0};
  h.dt_flow = 0;
  h.dt_bub = 5e-5;
  // an input that states nothing of the liquid takes the case's
  h.liquid_density = h.liquid_viscosity = 0;
  h.gravity = {0, 0, 0};
  return h;
}
}  // namespace

TEST(Handshake, MatchingSidesPass) {
  EXPECT_EQ(compare_handshakes(flow_side(), particle_side()), "");
}

TEST(Handshake, TextRoundTrip) {
  const Handshake h = flow_side();
  const Handshake g = Handshake::from_text(h.to_text());
  EXPECT_EQ(g.to_text(), h.to_text());
}

TEST(Handshake, DomainMismatchNamesBothBoxes) {
  Handshake p = particle_side();
  p.domain_hi[2] = 0.5;
  const std::string m = compare_handshakes(flow_side(), p);
  EXPECT_NE(m.find("domain"), std::string::npos) << m;
  EXPECT_NE(m.find("0.45"), std::string::npos) << m;
  EXPECT_NE(m.find("0.5"), std::string::npos) << m;
}

TEST(Handshake, TimeStepMismatchSaysWhatLammpsNeeds) {
  Handshake p = particle_side();
  p.dt_bub = 1e-4;
  const std::string m = compare_handshakes(flow_side(), p);
  EXPECT_NE(m.find("dt_flow = N_i dt_bub"), std::string::npos) << m;
  EXPECT_NE(m.find("needs timestep 5e-05 s"), std::string::npos) << m;  // what LAMMPS needs
  EXPECT_NE(m.find("0.0001"), std::string::npos) << m;                  // what it has
}

TEST(Handshake, FieldAndSubstepMismatches) {
  Handshake p = particle_side();
  p.substeps = 10;
  p.fields_in = {{"bubble_volume", 1}};
  const std::string m = compare_handshakes(flow_side(), p);
  EXPECT_NE(m.find("substeps N_i: bubbly-flow has 20"), std::string::npos) << m;
  EXPECT_NE(m.find("LAMMPS sends [bubble_volume:1]"), std::string::npos) << m;
}

TEST(Handshake, FieldParsing) {
  EXPECT_EQ(parse_field("u:3"), (FieldSpec{"u", 3}));
  EXPECT_EQ(parse_field("eps_l"), (FieldSpec{"eps_l", 1}));
  EXPECT_THROW(parse_field("u:x"), std::invalid_argument);
  EXPECT_THROW(parse_field(":3"), std::invalid_argument);
}

TEST(Handshake, TheLiquidIsStatedOnceAndAnyRestatementMustMatch) {
  Handshake p = particle_side();
  p.liquid_density = 1000;
  p.liquid_viscosity = 1.002e-3;
  p.gravity = {0, 0, -9.81};
  p.gravity_stated = true;
  EXPECT_EQ(compare_handshakes(flow_side(), p), "");
  p.liquid_density = 800;
  p.gravity = {0, 0, -9.8};
  const std::string m = compare_handshakes(flow_side(), p);
  EXPECT_NE(m.find("liquid density: bubbly-flow has 1000 kg/m^3 ([fluid] density); LAMMPS has 800"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("gravity: bubbly-flow has (0, 0, -9.81)"), std::string::npos) << m;
  EXPECT_NE(m.find("LAMMPS has (0, 0, -9.8)"), std::string::npos) << m;
  EXPECT_EQ(m.find("viscosity"), std::string::npos) << m;
  // round trip of the new keys
  const Handshake g = Handshake::from_text(p.to_text());
  EXPECT_EQ(g.to_text(), p.to_text());
  EXPECT_TRUE(g.gravity_stated);
}

TEST(Handshake, AnInputThatStatesNoStepsTakesTheCases) {
  Handshake p = particle_side();
  p.substeps = 0;  // fix bubble/couple without substeps
  p.dt_bub = 0;    // no timestep command, no restart file
  EXPECT_EQ(compare_handshakes(flow_side(), p), "");
  EXPECT_DOUBLE_EQ(bubble_step(flow_side()), 5e-5);
  // a stated N_i that differs is named with the way out
  p.substeps = 10;
  const std::string m = compare_handshakes(flow_side(), p);
  EXPECT_NE(m.find("substeps N_i: bubbly-flow has 20 ([coupling] substeps); LAMMPS has 10"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("drop it from the input"), std::string::npos) << m;
}

TEST(Handshake, BothSidesStartFromTheSameCheckpoint) {
  Handshake f = flow_side();
  Handshake p = particle_side();
  f.first_step = 100;
  p.first_bubble_step = 2000;  // 100 flow steps x N_i = 20
  EXPECT_EQ(compare_handshakes(f, p), "");
  p.first_bubble_step = 1990;
  const std::string m = compare_handshakes(f, p);
  EXPECT_NE(m.find("starts after flow step 100 (its --restart checkpoint), bubble step 2000"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("LAMMPS starts at step 1990"), std::string::npos) << m;
  const Handshake g = Handshake::from_text(p.to_text());
  EXPECT_EQ(g.first_bubble_step, 1990);
}

TEST(Handshake, TheLiquidAloneComparesAfterTheHandshake) {
  Handshake p = particle_side();
  EXPECT_EQ(compare_liquid(flow_side(), p), "");
  p.liquid_viscosity = 1e-3;
  EXPECT_NE(compare_liquid(flow_side(), p).find("liquid viscosity: bubbly-flow has 0.001002"),
            std::string::npos);
}

TEST(Handshake, PeriodicAxesMustAgree) {
  Handshake f = flow_side();
  Handshake p = particle_side();
  f.periodic = {true, true, false};
  p.periodic = {true, true, false};
  EXPECT_EQ(compare_handshakes(f, p), "");
  p.periodic = {false, false, false};
  const std::string m = compare_handshakes(f, p);
  EXPECT_NE(m.find("periodic axes: bubbly-flow has xy ([boundary] periodic on both faces); LAMMPS "
                   "has none"),
            std::string::npos)
      << m;
  EXPECT_EQ(Handshake::from_text(f.to_text()).periodic, f.periodic);
}
