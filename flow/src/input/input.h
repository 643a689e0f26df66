// Validated reading of a TOML case file: every key is looked up through one helper that knows
// where it stands in the file, and keys nobody asked for stop the run (STYLE.md habit 6).
#pragma once

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <toml++/toml.h>

namespace bubbly::flow {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Bounds {
  std::optional<double> min, max;
  bool min_exclusive = false;
  static Bounds positive() { return {0.0, std::nullopt, true}; }
  static Bounds at_least(double v) { return {v, std::nullopt, false}; }
  static Bounds any() { return {}; }
};

class Input {
 public:
  // Parses `path`; a syntax error becomes InputError "path:line:column: message".
  explicit Input(std::string path);

  // Applies "section.key=value" (TOML syntax for the value) on top of the file.
  void override_value(const std::string &assignment);

  double real(const std::string &section, const std::string &key, std::optional<double> fallback,
              Bounds bounds, const std::string &meaning);
  // fails naming the key unless v is finite
  void finite(const std::string &section, const std::string &key, double v,
              const std::string &meaning) const;
  long integer(const std::string &section, const std::string &key, std::optional<long> fallback,
               Bounds bounds, const std::string &meaning);
  bool boolean(const std::string &section, const std::string &key, std::optional<bool> fallback,
               const std::string &meaning);
  std::array<double, 3> real3(const std::string &section, const std::string &key,
                              std::optional<std::array<double, 3>> fallback,
                              const std::string &meaning);
  std::array<double, 2> real2(const std::string &section, const std::string &key,
                              std::optional<std::array<double, 2>> fallback,
                              const std::string &meaning);
  std::array<int, 3> int3(const std::string &section, const std::string &key,
                          std::optional<std::array<int, 3>> fallback, Bounds bounds,
                          const std::string &meaning);
  std::vector<std::string> strings(const std::string &section, const std::string &key,
                                   std::optional<std::vector<std::string>> fallback,
                                   const std::string &meaning);
  std::string text(const std::string &section, const std::string &key,
                   std::optional<std::string> fallback, const std::string &meaning);
  // A string that must be one of `choices`; the error lists them.
  std::string choice(const std::string &section, const std::string &key,
                     std::optional<std::string> fallback, const std::vector<std::string> &choices,
                     const std::string &meaning);
  bool has(const std::string &section, const std::string &key) const;
  // An array of tables [[name]]: registers it and returns its length (0 when absent). Its
  // entries are then read as sections "name#1", "name#2", ... and reported as "[[name]] #1".
  std::size_t table_array(const std::string &name, const std::string &meaning);

  // Throws for every section or key of the file that no lookup asked for.
  void reject_unknown() const;

  // "path:line: [section] key: message"
  [[noreturn]] void fail(const std::string &section, const std::string &key,
                         const std::string &message) const;
  const std::string &path() const { return path_; }

 private:
  const toml::node *find(const std::string &section, const std::string &key) const;
  // the table of a section, or of entry n of an array of tables ("name#n")
  const toml::table *section_table(const std::string &section) const;
  std::string where(const std::string &section, const std::string &key) const;
  void known(const std::string &section, const std::string &key, const std::string &meaning);
  // Records the key as known; returns its node, or nullptr when absent and a fallback exists.
  const toml::node *lookup(const std::string &section, const std::string &key, bool has_fallback,
                           const std::string &meaning);
  // A required key is absent: report a near-miss spelling of it if the section has one.
  [[noreturn]] void missing(const std::string &section, const std::string &key,
                            const std::string &meaning) const;

  std::string path_;
  toml::table table_;
  struct Known {
    std::string section, key, meaning;
  };
  std::vector<Known> known_;
  std::vector<std::string> overridden_;  // "section.key" set on the command line
  std::vector<std::string> arrays_;      // names registered by table_array
};

}  // namespace bubbly::flow
