// The bubbles' HDF5/XDMF time series (bubble_series.h).
#include "output/bubble_series.h"

#include <dlfcn.h>
#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "bubbly/coupler/text_file.h"

namespace bubbly::output {
namespace {

void check(herr_t e, const std::string &path, const std::string &what) {
  if (e < 0) throw std::runtime_error("HDF5 " + path + " failed: " + what);
}

void dataset(hid_t file, const std::string &path, const char *name, hid_t type, int rank,
             const hsize_t *dims, const void *data) {
  hid_t space = H5Screate_simple(rank, dims, nullptr);
  hid_t set = H5Dcreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (set < 0) {
    H5Sclose(space);
    throw std::runtime_error("HDF5 " + path + " failed: creating dataset " + name);
  }
  // a zero-length dataset has nothing to write (and no buffer)
  const herr_t e = dims[0] > 0 ? H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
  H5Dclose(set);
  H5Sclose(space);
  check(e, path, std::string("writing dataset ") + name);
}

void attribute(hid_t file, const std::string &path, const char *name, double value) {
  const hsize_t one = 1;
  hid_t space = H5Screate_simple(1, &one, nullptr);
  hid_t a = H5Acreate2(file, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT);
  const herr_t e = H5Awrite(a, H5T_NATIVE_DOUBLE, &value);
  H5Aclose(a);
  H5Sclose(space);
  check(e, path, std::string("writing attribute ") + name);
}

}  // namespace

BubbleSeries::BubbleSeries(std::string directory) : dir_(std::move(directory)) {
  // HDF5 comes in with the LAMMPS plugin, which LAMMPS unloads before MPI_Finalize and exit,
  // where HDF5's clean-up handlers run: keep the library mapped for the life of the process
  Dl_info info;
  if (dladdr(reinterpret_cast<void *>(&H5open), &info) && info.dli_fname)
    dlopen(info.dli_fname, RTLD_NOW | RTLD_NODELETE);
  std::filesystem::create_directories(dir_);
}

BubbleSeries::~BubbleSeries() = default;

std::string BubbleSeries::write(long step, double time, std::vector<Bubble> bubbles) {
  std::sort(bubbles.begin(), bubbles.end(),
            [](const Bubble &a, const Bubble &b) { return a.id < b.id; });
  char name[64];
  std::snprintf(name, sizeof name, "bubbles_%06ld.h5", step);
  const std::string path = dir_ + "/" + name, tmp = path + ".part";
  const std::size_t n = bubbles.size();
  std::vector<std::int64_t> id(n);
  std::vector<double> x(3 * n), v(3 * n), d(n);
  for (std::size_t i = 0; i < n; ++i) {
    id[i] = bubbles[i].id;
    for (int k = 0; k < 3; ++k) {
      x[3 * i + std::size_t(k)] = bubbles[i].x[k];
      v[3 * i + std::size_t(k)] = bubbles[i].v[k];
    }
    d[i] = bubbles[i].d;
  }
  hid_t file = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot create " + tmp);
  try {
    const hsize_t one[1] = {hsize_t(n)}, three[2] = {hsize_t(n), 3};
    dataset(file, tmp, "id", H5T_NATIVE_INT64, 1, one, id.data());
    dataset(file, tmp, "position", H5T_NATIVE_DOUBLE, 2, three, x.data());
    dataset(file, tmp, "velocity", H5T_NATIVE_DOUBLE, 2, three, v.data());
    dataset(file, tmp, "diameter", H5T_NATIVE_DOUBLE, 1, one, d.data());
    attribute(file, tmp, "time", time);
    attribute(file, tmp, "step", double(step));
  } catch (...) {
    H5Fclose(file);
    throw;
  }
  check(H5Fclose(file), tmp, "close (the disk full?); the previous file of this name is kept");
  std::filesystem::rename(tmp, path);
  written_.push_back({time, name, n});
  write_index();
  return path;
}

void BubbleSeries::write_index() const {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n<Domain>\n"
    << "<Grid Name=\"bubbles\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const auto &[t, file, count] : written_) {
    // a time without bubbles has no points to show; ParaView reads an empty Polyvertex badly
    if (count == 0) continue;
    auto item = [&](const char *set, const char *dims, const char *type, int bytes) {
      x << "<DataItem Dimensions=\"" << count << dims << "\" NumberType=\"" << type
        << "\" Precision=\"" << bytes << "\" Format=\"HDF\">" << file << ":/" << set
        << "</DataItem>\n";
    };
    x << "<Grid Name=\"" << file << "\" GridType=\"Uniform\">\n<Time Value=\"" << t << "\"/>\n"
      << "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << count << "\"/>\n"
      << "<Geometry GeometryType=\"XYZ\">\n";
    item("position", " 3", "Float", 8);
    x << "</Geometry>\n<Attribute Name=\"id\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    item("id", "", "Int", 8);
    x << "</Attribute>\n<Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">\n";
    item("velocity", " 3", "Float", 8);
    x << "</Attribute>\n<Attribute Name=\"diameter\" AttributeType=\"Scalar\" Center=\"Node\">\n";
    item("diameter", "", "Float", 8);
    x << "</Attribute>\n</Grid>\n";
  }
  x << "</Grid>\n</Domain>\n</Xdmf>\n";
  coupler::write_text_file(dir_ + "/bubbles.xmf", x.str());
}

}  // namespace bubbly::output
