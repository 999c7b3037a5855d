#pragma once
// Checked reading of values (value.hpp) with scene-style messages, "path: expected ..., got
// ...", each reported at the value's position; shared by scenes, queries and the grammar.
#include <functional>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "haze/input/diagnostics.hpp"
#include "haze/input/value.hpp"

namespace haze::input {

// How examples in messages are spelt: TOML's {hg = g, order = N} or JSON's {"hg": g, "order": N}.
enum class Syntax { toml, json };

class Reader {
 public:
  // `report` receives every error; it may throw (a JSON query stops at its first error).
  using Report = std::function<void(SourcePosition, std::string)>;
  Reader(Syntax syntax, Report report) : m_syntax(syntax), m_report(std::move(report)) {}

  Syntax syntax() const { return m_syntax; }
  // `toml_text` (examples written in TOML: {hg = g, order = N}, cutoff = 0) in this syntax.
  std::string spell(std::string_view toml_text) const;

  void error(SourcePosition at, std::string message) { m_report(at, std::move(message)); }
  // "path: expected <expected>, got <what v is>".
  void fail(const Value& v, const std::string& path, const std::string& expected);
  // A finite number in [lo, hi] (open at lo when open_lo), or nullopt after an error. `range`
  // (e.g. "in (0, 1]") names the interval in messages.
  std::optional<double> number(const Value& v, const std::string& path, double lo, double hi,
                               bool open_lo = false, const char* range = nullptr);
  // An integer in [lo, hi], or nullopt after an error.
  std::optional<long long> integer(const Value& v, const std::string& path, long long lo, long long hi,
                                   const std::string& range);
  // An array of exactly k finite numbers.
  std::optional<std::vector<double>> numbers(const Value& v, const std::string& path, std::size_t k,
                                             const std::string& expected);
  // A non-empty array of at most max_order + 1 finite numbers (series coefficients).
  std::optional<std::vector<double>> coefficients(const Value& v, const std::string& path);

  static std::string format(double v);

 private:
  std::optional<std::vector<double>> finite_numbers(const Value& v, const std::string& path);
  Syntax m_syntax;
  Report m_report;
};

// ", "-separated names.
std::string join(std::span<const std::string_view> names);

// Reads one table: hands out values by key and remembers which keys were read, so that
// every key left over is reported (unknown, or known but unused in this context).
class TableReader {
 public:
  TableReader(Reader& reader, Value table, std::string path)
      : m_reader(reader), m_table(table), m_path(std::move(path)) {}

  std::optional<Value> take(std::string_view key) {
    m_taken.insert(std::string(key));
    return m_table.get(key);
  }
  const std::string& path() const { return m_path; }
  std::string key_path(std::string_view key) const {
    return m_path.empty() ? std::string(key) : m_path + "." + std::string(key);
  }

  // Reports keys not taken. Keys in `known` are valid for this kind of table but not used
  // here (`unused_reason` says why); others are unknown. `expected` lists the valid keys.
  void finish(std::span<const std::string_view> expected, std::span<const std::string_view> known,
              std::string_view unused_reason, std::string_view table_name);
  void finish(std::span<const std::string_view> expected, std::string_view table_name) {
    finish(expected, {}, "", table_name);
  }

 private:
  Reader& m_reader;
  Value m_table;
  std::string m_path;
  std::set<std::string> m_taken;
};

}  // namespace haze::input
