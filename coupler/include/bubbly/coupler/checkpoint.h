// The coupled checkpoint: a pair of files at the same flow step N in the flow's output
// directory, checkpoint_N.h5 (bubbly-flow) and checkpoint_N.lammps (LAMMPS's restart file,
// written through fix bubble/couple). Each half exists under its final name only once it is
// complete (written as a temporary, then renamed), and each program removes its own older
// files only when a newer complete pair exists: at every instant of a run, once the first pair
// is written, a complete matching pair is on disk. `bubbly-flow --restart latest` and LAMMPS's
// `read_restart DIR/checkpoint_*.lammps` both pick the newest complete pair (LAMMPS's newest
// half is always part of one: it is renamed only after the flow has written its half).
// Standard library only; used by both programs.
#pragma once

#include <string>
#include <vector>

namespace bubbly::coupler::checkpoint {

enum class Half { flow, lammps };

// DIR/checkpoint_N.h5 or DIR/checkpoint_N.lammps; N is not zero-padded (LAMMPS's wildcard
// search in read_restart writes the number it found without padding)
std::string file(const std::string &dir, Half half, long step);
// what LAMMPS's 'restart' output writes to (its '*' becomes the LAMMPS timestep) before
// fix bubble/couple renames the complete file to file(dir, Half::lammps, N)
std::string lammps_partial_pattern(const std::string &dir);
std::string lammps_partial(const std::string &dir, long long timestep);

// the steps of one half's complete files in dir, ascending
std::vector<long> steps(const std::string &dir, Half half);
// the newest step with a complete pair (coupled) or flow file (not coupled); -1: none
long newest(const std::string &dir, bool coupled);
// keep the previous pair until a newer one is complete: removes `half`'s files older than
// newest(dir, coupled); returns how many it removed
int prune(const std::string &dir, Half half, bool coupled);
// a run that starts after first_step flow steps writes the later ones anew: removes `half`'s
// files after first_step (and, for LAMMPS, any partial file left by a crash)
int remove_after(const std::string &dir, Half half, long first_step);

// LAMMPS's restart files carry no checksum: fix bubble/couple writes one beside its half,
// FILE.sum (checksum_text of the file, written before the file gets its final name), and checks
// it when a run continues from the pair. Throws std::runtime_error when the file is unreadable.
std::string checksum_text(const std::string &path);
// "" when FILE.sum is absent or matches; otherwise what is wrong
std::string verify(const std::string &path);

}  // namespace bubbly::coupler::checkpoint
