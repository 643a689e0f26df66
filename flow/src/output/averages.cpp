#include "output/averages.h"

#include <stdexcept>

namespace bubbly::flow {
namespace {
const char *kFirstNames[] = {"u", "v", "w", "p", "eps_l"};
const char *kSecondNames[] = {"uu", "vv", "ww", "uv", "uw", "vw"};
const int kPairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
}  // namespace

TimeAverages::TimeAverages(std::size_t cells)
    : cells_(cells), sum_(kFirst + kSecond, std::vector<double>(cells, 0.0)) {}

void TimeAverages::add(const std::vector<NamedCellData> &f) {
  if (f.size() < std::size_t(kFirst)) throw std::logic_error("TimeAverages::add: fields missing");
  for (int q = 0; q < kFirst; ++q)
    for (std::size_t c = 0; c < cells_; ++c) sum_[std::size_t(q)][c] += f[std::size_t(q)].values[c];
  for (int q = 0; q < kSecond; ++q) {
    const auto &a = f[std::size_t(kPairs[q][0])].values, &b = f[std::size_t(kPairs[q][1])].values;
    auto &s = sum_[std::size_t(kFirst + q)];
    for (std::size_t c = 0; c < cells_; ++c) s[c] += a[c] * b[c];
  }
  ++samples_;
}

std::vector<NamedCellData> TimeAverages::results() const {
  std::vector<NamedCellData> out;
  if (samples_ == 0) return out;
  const double inv = 1.0 / double(samples_);
  for (int q = 0; q < kFirst; ++q) {
    NamedCellData d{std::string("mean_") + kFirstNames[q], sum_[std::size_t(q)]};
    for (auto &v : d.values) v *= inv;
    out.push_back(std::move(d));
  }
  NamedCellData tke{"tke", std::vector<double>(cells_, 0.0)};
  for (int q = 0; q < kSecond; ++q) {
    const auto &a = out[std::size_t(kPairs[q][0])].values,
               &b = out[std::size_t(kPairs[q][1])].values;
    NamedCellData d{std::string("rs_") + kSecondNames[q], sum_[std::size_t(kFirst + q)]};
    for (std::size_t c = 0; c < cells_; ++c) d.values[c] = d.values[c] * inv - a[c] * b[c];
    if (q < 3)
      for (std::size_t c = 0; c < cells_; ++c) tke.values[c] += 0.5 * d.values[c];
    out.push_back(std::move(d));
  }
  out.push_back(std::move(tke));
  return out;
}

std::vector<std::string> TimeAverages::state_names() const {
  std::vector<std::string> n;
  for (const char *s : kFirstNames) n.push_back(std::string("sum_") + s);
  for (const char *s : kSecondNames) n.push_back(std::string("sum_") + s);
  return n;
}

std::vector<NamedCellData> TimeAverages::state() const {
  std::vector<NamedCellData> out;
  const auto names = state_names();
  for (std::size_t q = 0; q < sum_.size(); ++q) out.push_back({names[q], sum_[q]});
  return out;
}

void TimeAverages::restore(const std::vector<std::vector<double>> &sums, long samples) {
  if (sums.size() != sum_.size()) throw std::logic_error("TimeAverages::restore: wrong count");
  sum_ = sums;
  samples_ = samples;
}

}  // namespace bubbly::flow
