// The coupled checkpoint pair's names and lifetime (checkpoint.h).
#include "bubbly/coupler/checkpoint.h"

#include <algorithm>
#include <cctype>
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

int prune(const std::string &dir, Half half, bool coupled) {
  const long keep = newest(dir, coupled);
  int removed = 0;
  std::error_code ec;
  for (const long s : steps(dir, half))
    if (s < keep && fs::remove(file(dir, half, s), ec)) ++removed;
  return removed;
}

int remove_after(const std::string &dir, Half half, long first_step) {
  int removed = 0;
  std::error_code ec;
  for (const long s : steps(dir, half))
    if (s > first_step && fs::remove(file(dir, half, s), ec)) ++removed;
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
