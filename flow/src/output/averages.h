// Running time averages of the cell-centred fields from a start time on (DESIGN.md "Output"):
// mean_<name> for u, v, w, p, eps_l, the Reynolds stresses rs_<ab> = <a'b'> = <ab> - <a><b>
// and tke = (rs_uu + rs_vv + rs_ww) / 2. Every sample has the same weight (fixed dt).
#pragma once

#include <vector>

#include "output/output.h"

namespace bubbly::flow {

class TimeAverages {
 public:
  explicit TimeAverages(std::size_t cells);
  // `fields` holds u, v, w, p, eps_l in this order, as cell_centred_fields() returns them.
  void add(const std::vector<NamedCellData> &fields);
  long samples() const { return samples_; }
  std::vector<NamedCellData> results() const;
  // the running sums, for checkpoints (names sum_*), and their restoration
  std::vector<NamedCellData> state() const;
  std::vector<std::string> state_names() const;
  void restore(const std::vector<std::vector<double>> &sums, long samples);

 private:
  static constexpr int kFirst = 5;   // u v w p eps_l
  static constexpr int kSecond = 6;  // uu vv ww uv uw vw
  std::size_t cells_;
  long samples_ = 0;
  std::vector<std::vector<double>> sum_;  // kFirst + kSecond arrays
};

}  // namespace bubbly::flow
