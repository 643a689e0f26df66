// The coupled checkpoint pair's names and lifetime (checkpoint.h).
#include "bubbly/coupler/checkpoint.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <filesystem>
#include <system_error>

namespace bubbly::coupler::checkpoint {
namespace fs = std::filesystem;

namespace {
const char *suffix(Half half) { return half == Half::flow ? ".h5" : ".lammps"; }
constexpr const char *kPrefix = "checkpoint_";
constexpr const char *kPartialPrefix = ".checkpoint_lammps.";

// the step of a name "checkpoint_<digits><suffix>", or -1
long step_of(const std::string &name, Half half) {
  const std::string pre = kPrefix, suf = suffix(half);
  if (name.size() <= pre.size() + suf.size() || name.compare(0, pre.size(), pre) != 0 ||
      name.compare(name.size() - suf.size(), suf.size(), suf) != 0)
    return -1;
  const std::string digits = name.substr(pre.size(), name.size() - pre.size() - suf.size());
  if (digits.empty() || digits.size() > 18 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return -1;
  return std::stol(digits);
}
}  // namespace

std::string file(const std::string &dir, Half half, long step) {
  return (fs::path(dir) / (kPrefix + std::to_string(step) + suffix(half))).string();
}

std::string lammps_partial_pattern(const std::string &dir) {
  return (fs::path(dir) / (std::string(kPartialPrefix) + "*.part")).string();
}

std::string lammps_partial(const std::string &dir, long long timestep) {
  return (fs::path(dir) / (kPartialPrefix + std::to_string(timestep) + ".part")).string();
}

std::vector<long> steps(const std::string &dir, Half half) {
  std::vector<long> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const long s = step_of(it->path().filename().string(), half);
    if (s >= 0) out.push_back(s);
  }
  std::sort(out.begin(), out.end());
  return out;
}

long newest(const std::string &dir, bool coupled) {
  const auto flow = steps(dir, Half::flow);
  if (!coupled) return flow.empty() ? -1 : flow.back();
  const auto lammps = steps(dir, Half::lammps);
  for (auto it = flow.rbegin(); it != flow.rend(); ++it)
    if (std::binary_search(lammps.begin(), lammps.end(), *it)) return *it;
  return -1;
}

namespace {
// a half and, for LAMMPS's, its checksum beside it
bool remove_half(const std::string &dir, Half half, long step) {
  std::error_code ec;
  const std::string path = file(dir, half, step);
  if (half == Half::lammps) fs::remove(path + ".sum", ec);
  return fs::remove(path, ec);
}
}  // namespace

int prune(const std::string &dir, Half half, bool coupled) {
  const long keep = newest(dir, coupled);
  int removed = 0;
  for (const long s : steps(dir, half))
    if (s < keep && remove_half(dir, half, s)) ++removed;
  return removed;
}

std::string checksum_text(const std::string &path) {
  // FNV-1a, 64 bits, over the file's bytes
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path + " for its checksum");
  std::uint64_t h = 0xcbf29ce484222325ULL;
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= std::uint64_t(static_cast<unsigned char>(buf[std::size_t(i)]));
      h *= 0x100000001b3ULL;
    }
  }
  char text[40];
  std::snprintf(text, sizeof text, "fnv1a64 %016llx", static_cast<unsigned long long>(h));
  return text;
}

std::string verify(const std::string &path) {
  std::ifstream sum(path + ".sum");
  if (!sum) return "";
  std::string stored;
  std::getline(sum, stored);
  const std::string actual = checksum_text(path);
  if (stored == actual) return "";
  return path + " does not match its checksum (" + path + ".sum has '" + stored + "', the file '" +
         actual + "'): the file is damaged";
}

int remove_after(const std::string &dir, Half half, long first_step) {
  int removed = 0;
  std::error_code ec;
  for (const long s : steps(dir, half))
    if (s > first_step && remove_half(dir, half, s)) ++removed;
  if (half == Half::lammps) {
    const std::string pre = kPartialPrefix;
    std::vector<fs::path> partial;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().filename().string().compare(0, pre.size(), pre) == 0)
        partial.push_back(it->path());
    for (const auto &p : partial)
      if (fs::remove(p, ec)) ++removed;
  }
  return removed;
}

}  // namespace bubbly::coupler::checkpoint
