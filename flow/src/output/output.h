// Field output: one parallel HDF5 file per output step with cell-centred datasets of shape
// (nz, ny, nx) and an XDMF index that ParaView opens as a time series (DESIGN.md "Output").
#pragma once

#include <mpi.h>

#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "grid/field.h"

namespace bubbly::flow {

struct NamedCellData {
  std::string name;
  std::vector<double> values;  // over the owned box, i fastest
};

// Collective: writes cell datasets of shape (nz, ny, nx), each rank its owned box, to `path`
// through `path.part` renamed at the end, so that a file under its name is always complete.
void write_cell_file(MPI_Comm comm, const std::string &path, const std::array<int, 3> &cells,
                     const IndexBox &owned, const std::vector<NamedCellData> &data,
                     const std::vector<std::pair<std::string, std::vector<double>>> &attributes);
// Collective: reads the owned box of each named dataset; fills the requested attributes.
std::vector<std::vector<double>> read_cell_file(
    MPI_Comm comm, const std::string &path, const std::array<int, 3> &cells, const IndexBox &owned,
    const std::vector<std::string> &names, std::map<std::string, std::vector<double>> *attributes);

class FieldWriter {
 public:
  FieldWriter(MPI_Comm comm, std::string directory, const std::array<int, 3> &cells,
              const std::array<double, 3> &origin, const std::array<double, 3> &spacing);
  // Collective. Writes <dir>/fields_<step>.h5 (through a temporary name, then renamed, so a
  // file that exists is complete) and rewrites <dir>/fields.xmf to list every output so far.
  std::string write(long step, double time, const IndexBox &owned,
                    const std::vector<NamedCellData> &data);

 private:
  void write_index() const;
  MPI_Comm comm_;
  std::string dir_;
  std::array<int, 3> cells_;
  std::array<double, 3> origin_, spacing_;
  struct Written {
    double time;
    std::string file;
    std::vector<std::string> datasets;
  };
  std::vector<Written> written_;
};

}  // namespace bubbly::flow
