// The coupling contract's rules that need more than a line (contract.h).
#include "bubbly/coupler/contract.h"

#include <sstream>

namespace bubbly::coupler::contract {

std::string filter_misfit(double width, int halo, const std::array<double, 3> &spacing) {
  const double hmin = std::min({spacing[0], spacing[1], spacing[2]});
  if (width <= halo * hmin && width <= kMaxFilterCells * hmin) return "";
  std::ostringstream m;
  m << "the filter half-width " << shortest(width) << " m reaches beyond the coupling halo of "
    << halo << " cells x " << shortest(hmin)
    << " m; raise [coupling] halo in the case file or lower 'filter' (at most " << kMaxFilterCells
    << " cells)";
  return m.str();
}

}  // namespace bubbly::coupler::contract
