// Registers bubbly's LAMMPS styles with the plugin loader (`plugin load bubblyplugin.so`).
#include "bubbly/coupler/coupler.h"
#include "fix_bubble_couple.h"
#include "fix_bubble_forces.h"
#include "fix_bubble_inject.h"
#include "fix_bubble_wall.h"
#include "fix_dsmc_bubble.h"
#include "lammps.h"
#include "lammpsplugin.h"
#include "pair_dsmc_bubble.h"
#include "version.h"

using namespace LAMMPS_NS;

namespace {
// A LAMMPS started beside bubbly-flow (-m 1) that ends its input without ever coupling (no fix
// bubble/couple, or no run after it) would leave the flow waiting for a peer until its
// watchdog fires. The plugin is unloaded (dlclose, in LAMMPS's destructor, MPI still up) on
// every rank: tell the flow then, through the peer search it waits in (coupler.h decline).
struct DeclineAtUnload {
  bool armed = false;
  ~DeclineAtUnload() {
    int initialized = 0, finalized = 0;
    MPI_Initialized(&initialized);
    MPI_Finalized(&finalized);
    if (armed && initialized && !finalized && !FixBubbleCouple::joined_coupling())
      bubbly::coupler::Coupler::decline(300.0);
  }
} decline_at_unload;
}  // namespace

static Fix *bubble_couple_creator(LAMMPS *lmp, int argc, char **argv) {
  return new FixBubbleCouple(lmp, argc, argv);
}

static Fix *dsmc_bubble_creator(LAMMPS *lmp, int argc, char **argv) {
  return new FixDSMCBubble(lmp, argc, argv);
}

static Fix *bubble_wall_creator(LAMMPS *lmp, int argc, char **argv) {
  return new FixBubbleWall(lmp, argc, argv);
}

static Fix *bubble_inject_creator(LAMMPS *lmp, int argc, char **argv) {
  return new FixBubbleInject(lmp, argc, argv);
}

static Fix *bubble_forces_creator(LAMMPS *lmp, int argc, char **argv) {
  return new FixBubbleForces(lmp, argc, argv);
}

static Pair *pair_dsmc_bubble_creator(LAMMPS *lmp) {
  return new PairDSMCBubble(lmp);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc) {
  {
    auto *l = static_cast<LAMMPS *>(lmp);
    decline_at_unload.armed = l->cscomm != MPI_COMM_NULL && l->cscomm != 0 &&
                              bubbly::coupler::Coupler::peer_exists(l->world);
  }
  auto register_plugin = (lammpsplugin_regfunc)regfunc;
  lammpsplugin_t plugin;
  plugin.version = LAMMPS_VERSION;
  plugin.style = "fix";
  plugin.name = "bubble/couple";
  plugin.info = "bubbly: coupling of bubbles to the bubbly-flow liquid solver";
  plugin.author = "the bubbly developers";
  plugin.creator.v2 = (lammpsplugin_factory2 *)&bubble_couple_creator;
  plugin.handle = handle;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "dsmc/bubble";
  plugin.info = "bubbly: DSMC collisions of bubbles (Kamath et al. 2020, Algorithm 3.1)";
  plugin.creator.v2 = (lammpsplugin_factory2 *)&dsmc_bubble_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "bubble/wall";
  plugin.info = "bubbly: hard-sphere collisions of bubbles with the box walls";
  plugin.creator.v2 = (lammpsplugin_factory2 *)&bubble_wall_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "bubble/inject";
  plugin.info = "bubbly: sparger (nozzles, gas flow rate) and removal at the free surface";
  plugin.creator.v2 = (lammpsplugin_factory2 *)&bubble_inject_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "bubble/forces";
  plugin.info = "bubbly: interphase forces and the bubbles' equation of motion (Euler, RK4)";
  plugin.creator.v2 = (lammpsplugin_factory2 *)&bubble_forces_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "pair";
  plugin.name = "dsmc/bubble";
  plugin.info = "bubbly: searching-scope neighbour list and collision parameters for DSMC";
  plugin.creator.v1 = (lammpsplugin_factory1 *)&pair_dsmc_bubble_creator;
  (*register_plugin)(&plugin, lmp);
}
