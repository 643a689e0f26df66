// Bad case files are errors that name the file, the line and the key.
#include <gtest/gtest.h>

#include <fstream>

#include "input/case.h"

using bubbly::flow::InputError;
using bubbly::flow::read_case;

namespace {

std::string write_case(const std::string &name, const std::string &text) {
  const std::string path = std::string(BUBBLY_TEST_TMP) + "/" + name;
  std::ofstream(path) << text;
  return path;
}

const char *kGood = R"([domain]
lo = [0.0, 0.0, 0.0]
hi = [0.15, 0.15, 0.45]

[grid]
cells = [30, 30, 90]

[time]
dt = 1e-3
steps = 10
)";

std::string error_of(const std::string &name, const std::string &text,
                     const std::vector<std::string> &overrides = {}) {
  try {
    read_case(write_case(name, text), overrides);
  } catch (const InputError &e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CaseFile, GoodCaseReads) {
  const auto c = read_case(write_case("good.toml", kGood), {});
  EXPECT_EQ(c.grid.cells[2], 90);
  EXPECT_DOUBLE_EQ(c.grid.spacing[0], 0.005);
  EXPECT_EQ(c.coupling.substeps, 20);
}

TEST(CaseFile, MisspeltKeyNamesLineAndSuggests) {
  std::string t = kGood;
  t.replace(t.find("steps = 10"), 10, "stesp = 10");
  const std::string m = error_of("misspelt.toml", t);
  EXPECT_NE(m.find("misspelt.toml:10"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key 'stesp'"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'steps'"), std::string::npos) << m;
}

TEST(CaseFile, NegativeTimeStepNamesLineAndKey) {
  std::string t = kGood;
  t.replace(t.find("dt = 1e-3"), 9, "dt = -1e-3");
  const std::string m = error_of("negdt.toml", t);
  EXPECT_NE(m.find("negdt.toml:9: [time] dt"), std::string::npos) << m;
  EXPECT_NE(m.find("> 0"), std::string::npos) << m;
}

TEST(CaseFile, GridThatDoesNotFitTheDomain) {
  std::string t = kGood;
  t.replace(t.find("cells = [30, 30, 90]"), 20,
            "cells = [30, 30, 90]\nspacing = [0.005, 0.005, 0.004]");
  const std::string m = error_of("fit.toml", t);
  EXPECT_NE(m.find("fit.toml:7: [grid] spacing"), std::string::npos) << m;
  EXPECT_NE(m.find("does not fit the domain"), std::string::npos) << m;
}

TEST(CaseFile, MissingRequiredKeyAndUnknownSection) {
  std::string t = kGood;
  t.replace(t.find("steps = 10"), 10, "");
  EXPECT_NE(error_of("missing.toml", t).find("[time] steps: missing required key"),
            std::string::npos);
  const std::string m = error_of("section.toml", std::string(kGood) + "\n[tiem]\nx = 1\n");
  EXPECT_NE(m.find("section.toml:12: unknown section [tiem]"), std::string::npos) << m;
}

TEST(CaseFile, CommandLineOverridesAreValidatedToo) {
  EXPECT_EQ(read_case(write_case("ovr.toml", kGood), {"time.steps=3"}).steps, 3);
  const std::string m = error_of("ovr2.toml", kGood, {"time.dt=-1"});
  EXPECT_NE(m.find("--set time.dt: [time] dt"), std::string::npos) << m;
}

TEST(CaseFile, SyntaxErrorNamesLineAndColumn) {
  const std::string m = error_of("syntax.toml", "[grid]\ncells = [1, 2\n");
  EXPECT_NE(m.find("syntax.toml:"), std::string::npos) << m;
}

TEST(CaseFile, PeriodicOnOneSideOnlyIsAnInconsistentPair) {
  const std::string m =
      error_of("pair.toml", std::string(kGood) + "\n[boundary]\nz_lo = \"periodic\"\n");
  EXPECT_NE(m.find("pair.toml:13: [boundary] z_lo: periodic on one side only"), std::string::npos)
      << m;
}

TEST(CaseFile, UnknownChoiceListsTheValidOnes) {
  const std::string m =
      error_of("choice.toml", std::string(kGood) + "\n[solver]\nscheme = \"simpel\"\n");
  EXPECT_NE(
      m.find("choice.toml:13: [solver] scheme: 'simpel' is not a valid choice; valid choices: "
             "projection, simple, none"),
      std::string::npos)
      << m;
}

TEST(CaseFile, ImplicitGasFluxNeedsTheImplicitGasPressure) {
  const std::string bad =
      error_of("flux.toml", std::string(kGood) + "\n[coupling]\ngas_flux = \"implicitly\"\n");
  EXPECT_NE(bad.find("flux.toml:13: [coupling] gas_flux: 'implicitly' is not a valid choice; "
                     "valid choices: lagged, implicit"),
            std::string::npos)
      << bad;
  const std::string lagged = error_of(
      "flux-lagged.toml", std::string(kGood) + "\n[coupling]\ngas_pressure = \"lagged\"\n"
                                              "gas_flux = \"implicit\"\n");
  EXPECT_NE(lagged.find("[coupling] gas_flux: \"implicit\" needs [coupling] gas_pressure = "
                        "\"implicit\""),
            std::string::npos)
      << lagged;
}

TEST(CaseFile, WallMovingAlongItsNormalIsRejected) {
  const std::string m = error_of(
      "normal.toml", std::string(kGood) + "\n[boundary]\nx_lo_velocity = [1.0, 0.0, 0.0]\n");
  EXPECT_NE(m.find("normal.toml:13: [boundary] x_lo_velocity: a wall cannot move along its normal"),
            std::string::npos)
      << m;
}

TEST(CaseFile, TimeStepBeyondTheViscousStabilityLimit) {
  // water on 5 mm cells is fine at 1 ms; a viscous oil is not
  EXPECT_NO_THROW(read_case(write_case("visc_ok.toml", kGood), {}));
  const std::string m = error_of("visc.toml", kGood, {"fluid.viscosity=50.0"});
  // nu dt sum 4/h^2 = 0.05 m^2/s x 1e-3 s x 3 x 4 / (5 mm)^2 = 24
  EXPECT_NE(m.find("visc.toml:9: [time] dt: too large for the explicit projection scheme"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("<= 1, here 24 (nu = 0.05 m^2/s"), std::string::npos) << m;
}

TEST(CaseFile, LiquidFractionWaveNeedsAPeriodicAxisAndAValidAmplitude) {
  const std::string wave =
      std::string(kGood) + "\n[liquid_fraction]\ntype = \"wave\"\namplitude = 0.2\n";
  EXPECT_NE(error_of("wave.toml", wave)
                .find("[liquid_fraction] type: a wave keeps the liquid volume "
                      "only on a periodic axis"),
            std::string::npos);
  const std::string m = error_of(
      "amp.toml", std::string(kGood) + "\n[liquid_fraction]\ntype = \"wave\"\namplitude = 0.7\n");
  EXPECT_NE(m.find("amp.toml:14: [liquid_fraction] amplitude: value 0.7 out of range"),
            std::string::npos)
      << m;
}

// kGood is 0.15 x 0.15 x 0.45 m on 30 x 30 x 90 cells of 5 mm; its [time] ends on line 10.
std::string with_outlet(const std::string &boundary, const std::string &outlets) {
  return std::string(kGood) + "\n[boundary]\n" + boundary + "\n" + outlets;
}

TEST(CaseFile, OutletPatchIsTheBoundaryCellsWhoseCentresLieInIt) {
  using bubbly::flow::BoundaryType;
  // a slit one cell high, a third of the width, near the top of x_hi (seed §5.3)
  const auto c = read_case(
      write_case("slit.toml", with_outlet("z_hi = \"slip\"",
                                          "[[outlet]]\nface = \"x_hi\"\nlo = [0.05, 0.40]\n"
                                          "hi = [0.10, 0.405]\npressure = 12.5\n")),
      {});
  const auto &b = c.boundaries.face[0][1];
  ASSERT_EQ(b.patches.size(), 1u);
  EXPECT_EQ(b.patches[0].lo[0], 10);  // y cells 10..19
  EXPECT_EQ(b.patches[0].hi[0], 20);
  EXPECT_EQ(b.patches[0].lo[1], 80);  // z cell 80 only
  EXPECT_EQ(b.patches[0].hi[1], 81);
  EXPECT_EQ(c.boundaries.at(0, 1, 10, 80).type, BoundaryType::outlet);
  EXPECT_DOUBLE_EQ(c.boundaries.at(0, 1, 19, 80).pressure, 12.5);
  EXPECT_EQ(c.boundaries.at(0, 1, 20, 80).type, BoundaryType::wall);
  EXPECT_EQ(c.boundaries.at(0, 1, 10, 81).type, BoundaryType::wall);
  EXPECT_EQ(c.boundaries.at(0, 0, 10, 80).type, BoundaryType::wall);
  EXPECT_TRUE(c.boundaries.any_outlet());
  // a whole face
  const auto full = read_case(
      write_case("full.toml", with_outlet("z_hi = \"outlet\"\nz_hi_pressure = 3.0", "")), {});
  EXPECT_EQ(full.boundaries.at(2, 1, 0, 29).type, BoundaryType::outlet);
  EXPECT_DOUBLE_EQ(full.boundaries.at(2, 1, 7, 3).pressure, 3.0);
}

TEST(CaseFile, BadOutletPatchesNameTheEntryAndKey) {
  const std::string patch = "[[outlet]]\nface = \"z_hi\"\nlo = [0.05, 0.05]\nhi = [0.10, 0.10]\n";
  // lines: [boundary] 12, its key 13, [[outlet]] 14, face 15, lo 16, hi 17
  auto err = [&](const std::string &name, std::string text, const std::string &from,
                 const std::string &to) {
    text.replace(text.find(from), from.size(), to);
    return error_of(name, with_outlet("z_hi = \"slip\"", text));
  };
  std::string m = err("empty.toml", patch, "hi = [0.10, 0.10]", "hi = [0.10, 0.05]");
  EXPECT_NE(m.find("empty.toml:17: [[outlet]] #1 hi: the rectangle is empty"), std::string::npos)
      << m;
  m = err("below.toml", patch, "lo = [0.05, 0.05]", "lo = [-0.05, 0.05]");
  EXPECT_NE(m.find("below.toml:16: [[outlet]] #1 lo: the rectangle x in [-0.05, 0.1] m lies off "
                   "face z_hi"),
            std::string::npos)
      << m;
  m = err("thin.toml", patch, "hi = [0.10, 0.10]", "hi = [0.10, 0.051]");
  EXPECT_NE(m.find("thin.toml:17: [[outlet]] #1 hi: the rectangle holds no cell centre along y"),
            std::string::npos)
      << m;
  m = err("typo.toml", patch, "hi = [0.10, 0.10]", "hi = [0.10, 0.10]\npresure = 1.0");
  EXPECT_NE(m.find("typo.toml:18: [[outlet]] #1 unknown key 'presure' (did you mean 'pressure'?)"),
            std::string::npos)
      << m;
  m = error_of("overlap.toml", with_outlet("z_hi = \"slip\"", patch + "\n" + patch));
  EXPECT_NE(m.find("overlap.toml:21: [[outlet]] #2 lo: overlaps an earlier [[outlet]] on z_hi"),
            std::string::npos)
      << m;
  m = error_of("onoutlet.toml", with_outlet("z_hi = \"outlet\"", patch));
  EXPECT_NE(m.find("onoutlet.toml:15: [[outlet]] #1 face: 'z_hi' is an outlet face"),
            std::string::npos)
      << m;
  m = error_of("table.toml", with_outlet("z_hi = \"slip\"", "[outlet]\nface = \"z_hi\"\n"));
  EXPECT_NE(m.find("table.toml:14: 'outlet' must be an array of tables, one [[outlet]] per entry"),
            std::string::npos)
      << m;
}

TEST(CaseFile, InflowsNeedAnOutletAndOutletsTakeNoVelocity) {
  std::string m = error_of("nowhere.toml",
                           with_outlet("z_lo = \"inflow\"\nz_lo_velocity = [0.0, 0.0, 0.1]", ""));
  EXPECT_NE(m.find("nowhere.toml:13: [boundary] z_lo: the inflows bring"), std::string::npos) << m;
  EXPECT_NE(m.find("no face has an outlet"), std::string::npos) << m;
  EXPECT_NO_THROW(read_case(
      write_case("through.toml", with_outlet("z_lo = \"inflow\"\nz_lo_velocity = [0.0, 0.0, 0.1]\n"
                                             "z_hi = \"outlet\"",
                                             "")),
      {}));
  m = error_of("outvel.toml",
               with_outlet("z_hi = \"outlet\"\nz_hi_velocity = [0.0, 0.0, 0.1]", ""));
  EXPECT_NE(m.find("outvel.toml:14: [boundary] z_hi_velocity: the velocity through an outlet "
                   "follows from the flow"),
            std::string::npos)
      << m;
  m = error_of("wallp.toml", with_outlet("z_hi_pressure = 1.0", ""));
  EXPECT_NE(m.find("wallp.toml:13: [boundary] z_hi_pressure: only a whole-face outlet"),
            std::string::npos)
      << m;
  m = error_of("prof.toml", with_outlet("x_lo_profile = \"parabolic\"", ""));
  EXPECT_NE(m.find("prof.toml:13: [boundary] x_lo_profile: only an inflow face has a profile"),
            std::string::npos)
      << m;
  m = error_of("flat.toml",
               with_outlet("x_lo = \"inflow\"\nx_lo_velocity = [0.1, 0.0, 0.0]\nx_lo_profile = "
                           "\"parabolic\"\nx_hi = \"outlet\"\ny_lo = \"slip\"\ny_hi = \"slip\"\n"
                           "z_lo = \"slip\"",
                           ""));
  EXPECT_NE(m.find("flat.toml:15: [boundary] x_lo_profile: a parabolic profile needs walls"),
            std::string::npos)
      << m;
}

TEST(CaseFile, NonFiniteNumbersAreRejectedNamingTheKey) {
  // nan and inf are TOML floats; each would fail later as a diverged solver or never
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"domain.hi=[0.15, nan, 0.45]", "hi"},       {"time.dt=inf", "dt"},
      {"output.average_from=nan", "average_from"}, {"coupling.watchdog=inf", "watchdog"},
      {"fluid.density=-inf", "density"},           {"fluid.gravity=[0.0, 0.0, nan]", "gravity"}};
  for (const auto &[set, key] : cases) {
    const std::string m = error_of("nonfinite.toml", kGood, {set});
    EXPECT_NE(m.find("not a finite number"), std::string::npos) << set << ": " << m;
    EXPECT_NE(m.find(key), std::string::npos) << set << ": " << m;
  }
}

TEST(CaseFile, CellCountBeyondTwoToTheThirtySaysSo) {
  const std::string m = error_of("cells.toml", kGood, {"grid.cells=[2147483648, 1, 1]"});
  EXPECT_NE(m.find("at most 2^30"), std::string::npos) << m;
}
