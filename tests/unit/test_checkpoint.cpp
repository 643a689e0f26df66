// The coupled checkpoint pair's bookkeeping (coupler/checkpoint.h): which pair is the newest
// complete one, and that pruning never leaves a moment without one.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "bubbly/coupler/checkpoint.h"
#include "bubbly/coupler/handshake.h"

using namespace bubbly::coupler;
namespace ck = bubbly::coupler::checkpoint;

namespace {
std::string fresh_dir(const std::string &name) {
  const auto d = std::filesystem::path(BUBBLY_TEST_TMP) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}
void touch(const std::string &path) { std::ofstream(path) << "x"; }
}  // namespace

TEST(Checkpoint, NamesAreUnpaddedAsLammpsWildcardWritesThem) {
  EXPECT_EQ(ck::file("out", ck::Half::flow, 120), "out/checkpoint_120.h5");
  EXPECT_EQ(ck::file("out", ck::Half::lammps, 120), "out/checkpoint_120.lammps");
  EXPECT_EQ(ck::lammps_partial("out", 2400), "out/.checkpoint_lammps.2400.part");
  EXPECT_EQ(ck::lammps_partial_pattern("out"), "out/.checkpoint_lammps.*.part");
}

TEST(Checkpoint, NewestCompletePairAndPruning) {
  const auto d = fresh_dir("checkpoint_pairs");
  EXPECT_EQ(ck::newest(d, true), -1);
  EXPECT_EQ(ck::newest(d + "/missing", true), -1);
  // the crash: the flow holds step 125, LAMMPS's newest is 120
  for (long s : {115L, 120L, 125L}) touch(ck::file(d, ck::Half::flow, s));
  for (long s : {115L, 120L}) touch(ck::file(d, ck::Half::lammps, s));
  touch(d + "/checkpoint_130.h5.part");         // a flow write cut short
  touch(ck::lammps_partial(d, 1250));           // a LAMMPS write cut short
  touch(d + "/checkpoint_x.lammps");            // not a step
  EXPECT_EQ(ck::newest(d, true), 120);
  EXPECT_EQ(ck::newest(d, false), 125);
  EXPECT_EQ(ck::steps(d, ck::Half::flow), (std::vector<long>{115, 120, 125}));
  // each side removes only its own files older than the newest pair
  EXPECT_EQ(ck::prune(d, ck::Half::flow, true), 1);
  EXPECT_EQ(ck::steps(d, ck::Half::flow), (std::vector<long>{120, 125}));
  EXPECT_EQ(ck::prune(d, ck::Half::lammps, true), 1);
  EXPECT_EQ(ck::steps(d, ck::Half::lammps), (std::vector<long>{120}));
  EXPECT_EQ(ck::newest(d, true), 120);
  // a run continued from 120 writes 125 anew and drops the crash's partial LAMMPS file
  EXPECT_EQ(ck::remove_after(d, ck::Half::flow, 120), 1);
  EXPECT_EQ(ck::remove_after(d, ck::Half::lammps, 120), 1);
  EXPECT_FALSE(std::filesystem::exists(ck::lammps_partial(d, 1250)));
  EXPECT_EQ(ck::newest(d, true), 120);
  // not coupled, the newest flow file alone is the checkpoint
  touch(ck::file(d, ck::Half::flow, 140));
  EXPECT_EQ(ck::prune(d, ck::Half::flow, false), 1);
  EXPECT_EQ(ck::steps(d, ck::Half::flow), (std::vector<long>{140}));
}

TEST(Checkpoint, HandshakeCarriesTheInterval) {
  Handshake h;
  h.checkpoint_every = 250;
  EXPECT_EQ(Handshake::from_text(h.to_text()).checkpoint_every, 250);
}

TEST(Checkpoint, ChecksumCatchesAFlippedBit) {
  const auto d = fresh_dir("checkpoint_sum");
  const std::string f = ck::file(d, ck::Half::lammps, 10);
  std::ofstream(f, std::ios::binary) << std::string(5000, 'a');
  EXPECT_EQ(ck::verify(f), "");  // no .sum: nothing to check
  std::ofstream(f + ".sum") << ck::checksum_text(f) << "\n";
  EXPECT_EQ(ck::verify(f), "");
  {
    std::fstream io(f, std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(2500);
    io.put('b');
  }
  EXPECT_NE(ck::verify(f).find("does not match its checksum"), std::string::npos);
  // the half and its checksum go together
  touch(ck::file(d, ck::Half::flow, 20));
  touch(ck::file(d, ck::Half::lammps, 20));
  EXPECT_EQ(ck::prune(d, ck::Half::lammps, true), 1);
  EXPECT_FALSE(std::filesystem::exists(f + ".sum"));
}
