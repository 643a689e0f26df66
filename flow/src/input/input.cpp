#include "input/input.h"

#include <algorithm>
#include <filesystem>
#include <cmath>
#include <sstream>

namespace bubbly::flow {
namespace {

std::size_t edit_distance(const std::string &a, const std::string &b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string describe_bounds(const Bounds &b) {
  std::ostringstream s;
  if (b.min) s << (b.min_exclusive ? "> " : ">= ") << *b.min;
  if (b.min && b.max) s << " and ";
  if (b.max) s << "<= " << *b.max;
  return s.str();
}

// "[section]", or "[[name]] #n" for entry n of an array of tables
std::string label(const std::string &section) {
  const auto hash = section.find('#');
  if (hash == std::string::npos) return "[" + section + "]";
  return "[[" + section.substr(0, hash) + "]] #" + section.substr(hash + 1);
}

bool in_bounds(double v, const Bounds &b) {
  if (b.min && (b.min_exclusive ? !(v > *b.min) : !(v >= *b.min))) return false;
  if (b.max && !(v <= *b.max)) return false;
  return true;
}

}  // namespace

Input::Input(std::string path) : path_(std::move(path)) {
  std::error_code ec;
  if (std::filesystem::is_directory(path_, ec))
    throw InputError(path_ + ": is a directory, not a case file (give the .toml file)");
  try {
    table_ = toml::parse_file(path_);
  } catch (const toml::parse_error &e) {
    std::ostringstream m;
    m << path_ << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
      << e.description();
    throw InputError(m.str());
  }
}

void Input::override_value(const std::string &assignment) {
  const auto eq = assignment.find('=');
  const auto dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq)
    throw InputError("--set " + assignment + ": expected section.key=value");
  const std::string section = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string value = assignment.substr(eq + 1);
  // TOML would take the first line and drop the rest without a word
  if (assignment.find_first_of("\n\r") != std::string::npos)
    throw InputError("--set " + section + "." + key +
                     ": the argument holds a line break; give one key=value per --set");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error &e) {
    throw InputError("--set " + assignment + ": value is not valid TOML: " +
                     std::string(e.description()) + " (quote strings: key='\"text\"')");
  }
  if (!table_.contains(section)) table_.insert(section, toml::table{});
  auto *sec = table_[section].as_table();
  if (!sec) throw InputError("--set " + assignment + ": '" + section + "' is not a section");
  sec->insert_or_assign(key, *parsed["v"].node());
  overridden_.push_back(section + "." + key);
}

const toml::table *Input::section_table(const std::string &section) const {
  const auto hash = section.find('#');
  if (hash == std::string::npos) return table_[section].as_table();
  const auto *arr = table_[section.substr(0, hash)].as_array();
  const std::size_t n = std::stoul(section.substr(hash + 1));
  if (!arr || n < 1 || n > arr->size()) return nullptr;
  return (*arr)[n - 1].as_table();
}

const toml::node *Input::find(const std::string &section, const std::string &key) const {
  const auto *sec = section_table(section);
  if (!sec) return nullptr;
  return sec->get(key);
}

std::size_t Input::table_array(const std::string &name, const std::string &meaning) {
  arrays_.push_back(name);
  const auto *node = table_.get(name);
  if (!node) return 0;
  const auto *arr = node->as_array();
  if (!arr || !arr->is_array_of_tables())
    throw InputError(path_ + ":" + std::to_string(node->source().begin.line) + ": '" + name +
                     "' must be an array of tables, one [[" + name + "]] per entry (" + meaning +
                     ")");
  return arr->size();
}

std::string Input::where(const std::string &section, const std::string &key) const {
  std::ostringstream s;
  if (std::find(overridden_.begin(), overridden_.end(), section + "." + key) != overridden_.end()) {
    s << "--set " << section << "." << key;
    return s.str();
  }
  s << path_;
  if (const auto *n = find(section, key); n && n->source().begin.line > 0)
    s << ":" << n->source().begin.line;
  else if (const auto *sec = section_table(section); sec && sec->source().begin.line > 0)
    s << ":" << sec->source().begin.line;
  return s.str();
}

void Input::fail(const std::string &section, const std::string &key,
                 const std::string &message) const {
  throw InputError(where(section, key) + ": " + label(section) + " " + key + ": " + message);
}

void Input::missing(const std::string &section, const std::string &key,
                    const std::string &meaning) const {
  if (const auto *sec = section_table(section))
    for (const auto &[name, node] : *sec) {
      const std::string typo(name.str());
      // a key the section knows is no typo of the missing one ('lo' for a missing 'hi')
      const bool valid = std::any_of(known_.begin(), known_.end(), [&](const Known &k) {
        return k.section == section && k.key == typo;
      });
      if (!valid && typo != key && edit_distance(typo, key) <= 2)
        throw InputError(where(section, typo) + ": " + label(section) + " unknown key '" + typo +
                         "' (did you mean '" + key + "'? it is required: " + meaning + ")");
    }
  fail(section, key, "missing required key (" + meaning + ")");
}

void Input::known(const std::string &section, const std::string &key, const std::string &meaning) {
  known_.push_back({section, key, meaning});
}

const toml::node *Input::lookup(const std::string &section, const std::string &key,
                                bool has_fallback, const std::string &meaning) {
  known(section, key, meaning);
  const auto *n = find(section, key);
  if (!n && !has_fallback) missing(section, key, meaning);
  return n;
}

bool Input::has(const std::string &section, const std::string &key) const {
  return find(section, key) != nullptr;
}

double Input::real(const std::string &section, const std::string &key,
                   std::optional<double> fallback, Bounds bounds, const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  double v = 0;
  if (!n) {
    v = *fallback;
  } else if (auto d = n->value<double>()) {
    v = *d;
  } else {
    fail(section, key, "expected a number (" + meaning + ")");
  }
  finite(section, key, v, meaning);
  if (!in_bounds(v, bounds)) {
    std::ostringstream m;
    m << "value " << v << " out of range: must be " << describe_bounds(bounds) << " (" << meaning
      << ")";
    fail(section, key, m.str());
  }
  return v;
}

void Input::finite(const std::string &section, const std::string &key, double v,
                   const std::string &meaning) const {
  // nan and inf are valid TOML floats, but no quantity of a case is one: refuse them here,
  // rather than as a diverged solver or a silent never later
  if (!std::isfinite(v)) {
    std::ostringstream m;
    m << "value " << v << " is not a finite number (" << meaning << ")";
    fail(section, key, m.str());
  }
}

long Input::integer(const std::string &section, const std::string &key,
                    std::optional<long> fallback, Bounds bounds, const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  long v = 0;
  if (!n) {
    v = *fallback;
  } else if (n->is_integer()) {
    v = long(n->as_integer()->get());
  } else {
    fail(section, key, "expected an integer (" + meaning + ")");
  }
  if (!in_bounds(double(v), bounds)) {
    std::ostringstream m;
    m << "value " << v << " out of range: must be " << describe_bounds(bounds) << " (" << meaning
      << ")";
    fail(section, key, m.str());
  }
  return v;
}

bool Input::boolean(const std::string &section, const std::string &key,
                    std::optional<bool> fallback, const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  if (!n) return *fallback;
  if (!n->is_boolean()) fail(section, key, "expected true or false (" + meaning + ")");
  return n->as_boolean()->get();
}

std::array<double, 3> Input::real3(const std::string &section, const std::string &key,
                                   std::optional<std::array<double, 3>> fallback,
                                   const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  if (!n) return *fallback;
  const auto *arr = n->as_array();
  std::array<double, 3> v{};
  if (!arr || arr->size() != 3)
    fail(section, key, "expected three numbers [x, y, z] (" + meaning + ")");
  for (std::size_t d = 0; d < 3; ++d) {
    auto x = (*arr)[d].value<double>();
    if (!x) fail(section, key, "expected three numbers [x, y, z] (" + meaning + ")");
    finite(section, key, *x, meaning);
    v[d] = *x;
  }
  return v;
}

std::array<double, 2> Input::real2(const std::string &section, const std::string &key,
                                   std::optional<std::array<double, 2>> fallback,
                                   const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  if (!n) return *fallback;
  const auto *arr = n->as_array();
  std::array<double, 2> v{};
  if (!arr || arr->size() != 2) fail(section, key, "expected two numbers [a, b] (" + meaning + ")");
  for (std::size_t d = 0; d < 2; ++d) {
    auto x = (*arr)[d].value<double>();
    if (!x) fail(section, key, "expected two numbers [a, b] (" + meaning + ")");
    finite(section, key, *x, meaning);
    v[d] = *x;
  }
  return v;
}

std::array<int, 3> Input::int3(const std::string &section, const std::string &key,
                               std::optional<std::array<int, 3>> fallback, Bounds bounds,
                               const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  if (!n) return *fallback;
  const auto *arr = n->as_array();
  std::array<int, 3> v{};
  if (!arr || arr->size() != 3)
    fail(section, key, "expected three integers [nx, ny, nz] (" + meaning + ")");
  for (std::size_t d = 0; d < 3; ++d) {
    const auto *x = (*arr)[d].as_integer();
    if (!x) fail(section, key, "expected three integers [nx, ny, nz] (" + meaning + ")");
    if (!in_bounds(double(x->get()), bounds) || x->get() > (1 << 30))
      fail(section, key,
           "value " + std::to_string(x->get()) + " out of range: must be " +
               describe_bounds(bounds) + " and at most 2^30 = 1073741824 (" + meaning + ")");
    v[d] = int(x->get());
  }
  return v;
}

std::vector<std::string> Input::strings(const std::string &section, const std::string &key,
                                        std::optional<std::vector<std::string>> fallback,
                                        const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  if (!n) return *fallback;
  const auto *arr = n->as_array();
  if (!arr) fail(section, key, "expected a list of strings (" + meaning + ")");
  std::vector<std::string> v;
  for (const auto &e : *arr) {
    auto s = e.value<std::string>();
    if (!s) fail(section, key, "expected a list of strings (" + meaning + ")");
    v.push_back(*s);
  }
  return v;
}

std::string Input::text(const std::string &section, const std::string &key,
                        std::optional<std::string> fallback, const std::string &meaning) {
  const auto *n = lookup(section, key, fallback.has_value(), meaning);
  if (!n) return *fallback;
  auto v = n->value<std::string>();
  if (!v) fail(section, key, "expected a string in quotes (" + meaning + ")");
  return *v;
}

std::string Input::choice(const std::string &section, const std::string &key,
                          std::optional<std::string> fallback,
                          const std::vector<std::string> &choices, const std::string &meaning) {
  const std::string v = text(section, key, std::move(fallback), meaning);
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string list;
  for (const auto &c : choices) list += (list.empty() ? "" : ", ") + c;
  fail(section, key, "'" + v + "' is not a valid choice; valid choices: " + list);
}

void Input::reject_unknown() const {
  // the keys of one table that no lookup of `section` asked for stop the run
  auto check_keys = [&](const std::string &section, const toml::table &tbl) {
    std::vector<std::string> keys;
    for (const auto &k : known_)
      if (k.section == section) keys.push_back(k.key);
    for (const auto &[key_name, key_node] : tbl) {
      const std::string key(key_name.str());
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
      std::ostringstream m;
      m << where(section, key) << ": " << label(section) << " unknown key '" << key << "'";
      std::string best;
      std::size_t best_d = 3;
      for (const auto &k : keys)
        if (auto d = edit_distance(k, key); d < best_d) {
          best_d = d;
          best = k;
        }
      if (!best.empty()) m << " (did you mean '" << best << "'?)";
      m << "; valid keys:";
      for (const auto &k : keys) m << " " << k;
      throw InputError(m.str());
    }
  };
  for (const auto &[sec_name, sec_node] : table_) {
    const std::string section(sec_name.str());
    if (std::find(arrays_.begin(), arrays_.end(), section) != arrays_.end()) {
      const auto &arr = *sec_node.as_array();  // table_array checked the shape
      for (std::size_t n = 0; n < arr.size(); ++n)
        check_keys(section + "#" + std::to_string(n + 1), *arr[n].as_table());
      continue;
    }
    bool asked = false;
    for (const auto &k : known_) asked = asked || k.section == section;
    if (!asked) {
      std::vector<std::string> sections;
      for (const auto &k : known_)
        if (k.section.find('#') == std::string::npos &&
            std::find(sections.begin(), sections.end(), "[" + k.section + "]") == sections.end())
          sections.push_back("[" + k.section + "]");
      for (const auto &a : arrays_) sections.push_back("[[" + a + "]]");
      std::ostringstream m;
      m << path_ << ":" << sec_node.source().begin.line << ": unknown section [" << section
        << "]; valid sections:";
      for (const auto &s : sections) m << " " << s;
      throw InputError(m.str());
    }
    const auto *tbl = sec_node.as_table();
    if (!tbl)
      throw InputError(path_ + ":" + std::to_string(sec_node.source().begin.line) + ": '" +
                       section + "' must be a [section]");
    check_keys(section, *tbl);
  }
}

}  // namespace bubbly::flow
