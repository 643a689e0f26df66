// The bubbles as a particle time series beside bubbly-flow's fields: one HDF5 file per output
// time (bubbles_<step>.h5: id, position, velocity, diameter, sorted by id) and an XDMF index
// (bubbles.xmf, Polyvertex) that ParaView opens next to fields.xmf, at the same times. Free of
// LAMMPS and MPI (the caller gathers the bubbles); each file is written as NAME.part, checked
// and renamed, so a failed write leaves the previous file whole.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bubbly::output {

struct Bubble {
  std::int64_t id;
  double x[3], v[3], d;
};

class BubbleSeries {
 public:
  explicit BubbleSeries(std::string directory);
  ~BubbleSeries();
  BubbleSeries(const BubbleSeries &) = delete;
  BubbleSeries &operator=(const BubbleSeries &) = delete;
  // writes bubbles_<step>.h5 (bubbles sorted by id here) and rewrites the index; returns the
  // file's path; throws std::runtime_error naming the file and the cause
  std::string write(long step, double time, std::vector<Bubble> bubbles);

 private:
  struct Written {
    double time;
    std::string file;
    std::size_t count;
  };
  void write_index() const;
  std::string dir_;
  std::vector<Written> written_;
};

}  // namespace bubbly::output
