#include "output/output.h"

#include <hdf5.h>

#include "bubbly/coupler/text_file.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <map>
#include <stdexcept>

namespace bubbly::flow {

FieldWriter::FieldWriter(MPI_Comm comm, std::string directory, const std::array<int, 3> &cells,
                         const std::array<double, 3> &origin, const std::array<double, 3> &spacing)
    : comm_(comm), dir_(std::move(directory)), cells_(cells), origin_(origin), spacing_(spacing) {
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (rank == 0) std::filesystem::create_directories(dir_);
  MPI_Barrier(comm_);
}

namespace {
void check(herr_t e, const char *what, const std::string &path = "") {
  if (e < 0)
    throw std::runtime_error(std::string("HDF5 ") + (path.empty() ? "output" : path) +
                             " failed: " + what);
}
void attribute(hid_t obj, const char *name, const double *v, hsize_t n) {
  hid_t space = H5Screate_simple(1, &n, nullptr);
  hid_t a = H5Acreate2(obj, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  check(H5Awrite(a, H5T_NATIVE_DOUBLE, v), name);
  H5Aclose(a);
  H5Sclose(space);
}
// A dataset's checksum: the sum mod 2^64 of a hash of each value's bits and its global cell
// index. Sums commute, so every rank adds its own cells and one reduction gives the same
// number for every layout; a flipped bit anywhere changes it.
std::uint64_t mix(std::uint64_t z) {  // splitmix64's finaliser
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
std::uint64_t checksum(MPI_Comm comm, const std::array<int, 3> &cells, const IndexBox &owned,
                       const std::vector<double> &values) {
  std::uint64_t sum = 0;
  std::size_t q = 0;
  coupler::for_each_cell(owned, [&](int i, int j, int k) {
    const std::uint64_t index =
        std::uint64_t(i) + std::uint64_t(cells[0]) * (std::uint64_t(j) + std::uint64_t(cells[1]) * std::uint64_t(k));
    std::uint64_t bits = 0;
    std::memcpy(&bits, &values[q++], sizeof bits);
    sum += mix(bits ^ mix(index + 0x9e3779b97f4a7c15ULL));
  });
  std::uint64_t total = 0;
  MPI_Allreduce(&sum, &total, 1, MPI_UINT64_T, MPI_SUM, comm);
  return total;
}
constexpr const char *kChecksum = "checksum";
}  // namespace

void write_cell_file(MPI_Comm comm, const std::string &path, const std::array<int, 3> &cells,
                     const IndexBox &owned, const std::vector<NamedCellData> &data,
                     const std::vector<std::pair<std::string, std::vector<double>>> &attributes) {
  const std::string tmp_path = path + ".part";
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  check(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "set MPI-IO");
  hid_t file = H5Fcreate(tmp_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl);
  H5Pclose(fapl);
  if (file < 0) throw std::runtime_error("cannot create " + tmp_path);
  const hsize_t dims[3] = {hsize_t(cells[2]), hsize_t(cells[1]), hsize_t(cells[0])};
  const hsize_t start[3] = {hsize_t(owned.lo[2]), hsize_t(owned.lo[1]), hsize_t(owned.lo[0])};
  const hsize_t count[3] = {hsize_t(owned.extent(2)), hsize_t(owned.extent(1)),
                            hsize_t(owned.extent(0))};
  hid_t xfer = H5Pcreate(H5P_DATASET_XFER);
  H5Pset_dxpl_mpio(xfer, H5FD_MPIO_COLLECTIVE);
  for (const auto &d : data) {
    hid_t filespace = H5Screate_simple(3, dims, nullptr);
    hid_t dset = H5Dcreate2(file, d.name.c_str(), H5T_NATIVE_DOUBLE, filespace, H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT);
    check(H5Sselect_hyperslab(filespace, H5S_SELECT_SET, start, nullptr, count, nullptr), "select");
    hid_t memspace = H5Screate_simple(3, count, nullptr);
    check(H5Dwrite(dset, H5T_NATIVE_DOUBLE, memspace, filespace, xfer, d.values.data()),
          ("writing dataset " + d.name).c_str(), tmp_path);
    {
      const std::uint64_t sum = checksum(comm, cells, owned, d.values);
      hid_t scalar = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(dset, kChecksum, H5T_NATIVE_UINT64, scalar, H5P_DEFAULT, H5P_DEFAULT);
      check(H5Awrite(a, H5T_NATIVE_UINT64, &sum), "checksum", tmp_path);
      H5Aclose(a);
      H5Sclose(scalar);
    }
    H5Sclose(memspace);
    H5Dclose(dset);
    H5Sclose(filespace);
  }
  H5Pclose(xfer);
  for (const auto &[name, values] : attributes)
    attribute(file, name.c_str(), values.data(), hsize_t(values.size()));
  check(H5Fclose(file), "close (the disk full?); the previous file of this name is kept",
        tmp_path);
  // a file under its final name is complete: rename only after every rank has closed it
  MPI_Barrier(comm);
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) std::filesystem::rename(tmp_path, path);
  MPI_Barrier(comm);
}

std::vector<std::vector<double>> read_cell_file(
    MPI_Comm comm, const std::string &path, const std::array<int, 3> &cells, const IndexBox &owned,
    const std::vector<std::string> &names, std::map<std::string, std::vector<double>> *attributes) {
  hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  check(H5Pset_fapl_mpio(fapl, comm, MPI_INFO_NULL), "set MPI-IO");
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl);
  H5Pclose(fapl);
  if (file < 0) throw std::runtime_error("cannot open " + path + " (missing or not HDF5)");
  const hsize_t start[3] = {hsize_t(owned.lo[2]), hsize_t(owned.lo[1]), hsize_t(owned.lo[0])};
  const hsize_t count[3] = {hsize_t(owned.extent(2)), hsize_t(owned.extent(1)),
                            hsize_t(owned.extent(0))};
  std::vector<std::vector<double>> out;
  for (const auto &n : names) {
    hid_t dset = H5Dopen2(file, n.c_str(), H5P_DEFAULT);
    if (dset < 0) {
      H5Fclose(file);
      throw std::runtime_error(path + " has no dataset '" + n + "'");
    }
    hid_t filespace = H5Dget_space(dset);
    hsize_t dims[3] = {0, 0, 0};
    if (H5Sget_simple_extent_ndims(filespace) != 3 ||
        (H5Sget_simple_extent_dims(filespace, dims, nullptr), dims[0] != hsize_t(cells[2]) ||
                                                                  dims[1] != hsize_t(cells[1]) ||
                                                                  dims[2] != hsize_t(cells[0]))) {
      H5Sclose(filespace);
      H5Dclose(dset);
      H5Fclose(file);
      throw std::runtime_error(path + ": dataset '" + n + "' does not match the grid of the case");
    }
    check(H5Sselect_hyperslab(filespace, H5S_SELECT_SET, start, nullptr, count, nullptr), "select");
    hid_t memspace = H5Screate_simple(3, count, nullptr);
    std::vector<double> v(std::size_t(owned.cells()));
    check(H5Dread(dset, H5T_NATIVE_DOUBLE, memspace, filespace, H5P_DEFAULT, v.data()), n.c_str());
    H5Sclose(memspace);
    H5Sclose(filespace);
    // files written before checksums have none: those load unchecked
    std::uint64_t stored = 0;
    const bool has_sum = H5Aexists(dset, kChecksum) > 0;
    if (has_sum) {
      hid_t a = H5Aopen(dset, kChecksum, H5P_DEFAULT);
      check(H5Aread(a, H5T_NATIVE_UINT64, &stored), "checksum", path);
      H5Aclose(a);
    }
    H5Dclose(dset);
    if (has_sum && checksum(comm, cells, owned, v) != stored) {
      H5Fclose(file);
      throw std::runtime_error(path + ": dataset '" + n + "' does not match its checksum (the "
                               "file is damaged)");
    }
    out.push_back(std::move(v));
  }
  if (attributes)
    for (auto &[name, values] : *attributes) {
      hid_t a = H5Aopen(file, name.c_str(), H5P_DEFAULT);
      if (a < 0) {
        H5Fclose(file);
        throw std::runtime_error(path + " has no attribute '" + name + "'");
      }
      hid_t space = H5Aget_space(a);
      values.resize(std::size_t(H5Sget_simple_extent_npoints(space)));
      check(H5Aread(a, H5T_NATIVE_DOUBLE, values.data()), name.c_str());
      H5Sclose(space);
      H5Aclose(a);
    }
  H5Fclose(file);
  return out;
}

std::string FieldWriter::write(long step, double time, const IndexBox &owned,
                               const std::vector<NamedCellData> &data) {
  char name[64];
  std::snprintf(name, sizeof name, "fields_%06ld.h5", step);
  const std::string path = dir_ + "/" + name;
  write_cell_file(comm_, path, cells_, owned, data,
                  {{"time", {time}},
                   {"step", {double(step)}},
                   {"origin", {origin_[0], origin_[1], origin_[2]}},
                   {"spacing", {spacing_[0], spacing_[1], spacing_[2]}}});
  Written w{time, name, {}};
  for (const auto &d : data) w.datasets.push_back(d.name);
  written_.push_back(std::move(w));
  int rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (rank == 0) write_index();
  MPI_Barrier(comm_);
  return path;
}

void FieldWriter::write_index() const {
  std::ostringstream x;
  x.precision(17);
  // cell data on a 3D CoRectMesh: node counts are cells + 1, ordered z, y, x
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"fields\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto &[t, file, datasets] : written_) {
    x << "<Grid Name=\"" << file << "\" GridType=\"Uniform\">\n<Time Value=\"" << t << "\"/>\n"
      << "<Topology TopologyType=\"3DCoRectMesh\" Dimensions=\"" << cells_[2] + 1 << " "
      << cells_[1] + 1 << " " << cells_[0] + 1 << "\"/>\n"
      << "<Geometry GeometryType=\"ORIGIN_DXDYDZ\">\n"
      << "<DataItem Dimensions=\"3\" Format=\"XML\">" << origin_[2] << " " << origin_[1] << " "
      << origin_[0] << "</DataItem>\n"
      << "<DataItem Dimensions=\"3\" Format=\"XML\">" << spacing_[2] << " " << spacing_[1] << " "
      << spacing_[0] << "</DataItem>\n</Geometry>\n";
    for (const auto &n : datasets)
      x << "<Attribute Name=\"" << n << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "<DataItem Dimensions=\"" << cells_[2] << " " << cells_[1] << " " << cells_[0]
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" << file << ":/" << n
        << "</DataItem>\n</Attribute>\n";
    x << "</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  coupler::write_text_file(dir_ + "/fields.xmf", x.str());
}

}  // namespace bubbly::flow
