#include "haze/input/reader.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "haze/input/limits.hpp"

namespace haze::input {

std::string Reader::spell(std::string_view toml_text) const {
  std::string s(toml_text);
  if (m_syntax == Syntax::toml) return s;
  // Every `name = ` (a maximal run of ASCII letters and underscores) becomes `"name": `.
  auto word = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_'; };
  std::string out;
  out.reserve(s.size() + 16);
  for (std::size_t i = 0; i < s.size();) {
    if (!word(s[i])) {
      out += s[i++];
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && word(s[j])) ++j;
    if (s.compare(j, 3, " = ") == 0) {
      out += '"';
      out.append(s, i, j - i);
      out += "\": ";
      i = j + 3;
    } else {
      out.append(s, i, j - i);
      i = j;
    }
  }
  return out;
}

std::string Reader::format(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

void Reader::fail(const Value& v, const std::string& path, const std::string& expected) {
  error(v.position(), path + ": expected " + expected + ", got " + v.describe());
}

std::optional<double> Reader::number(const Value& v, const std::string& path, double lo, double hi, bool open_lo,
                                     const char* range) {
  auto x = v.number();
  if (!x || !std::isfinite(*x)) {
    fail(v, path, range ? std::string("a number ") + range : "a finite number");
    return std::nullopt;
  }
  if (*x < lo || *x > hi || (open_lo && *x == lo)) {
    error(v.position(), path + ": expected a number " + (range ? range : "in range") + ", got " + format(*x));
    return std::nullopt;
  }
  return x;
}

std::optional<long long> Reader::integer(const Value& v, const std::string& path, long long lo, long long hi,
                                         const std::string& range) {
  if (!v.is_integer()) {
    fail(v, path, "an integer " + range);
    return std::nullopt;
  }
  if (v.integer() < lo || v.integer() > hi) {
    error(v.position(), path + ": expected an integer " + range + ", got " + std::to_string(v.integer()));
    return std::nullopt;
  }
  return v.integer();
}

std::optional<std::vector<double>> Reader::finite_numbers(const Value& v, const std::string& path) {
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Value e = v.at(i);
    auto x = e.number();
    if (!x || !std::isfinite(*x)) {
      fail(e, path + "[" + std::to_string(i) + "]", "a finite number");
      return std::nullopt;
    }
    out.push_back(*x);
  }
  return out;
}

std::optional<std::vector<double>> Reader::numbers(const Value& v, const std::string& path, std::size_t k,
                                                   const std::string& expected) {
  if (!v.is_array() || v.size() != k) {
    fail(v, path, expected);
    return std::nullopt;
  }
  return finite_numbers(v, path);
}

std::optional<std::vector<double>> Reader::coefficients(const Value& v, const std::string& path) {
  if (!v.is_array() || v.size() == 0) {
    fail(v, path, "a non-empty array of numbers");
    return std::nullopt;
  }
  auto out = finite_numbers(v, path);
  if (out && out->size() > static_cast<std::size_t>(max_order) + 1) {
    error(v.position(), path + ": expected at most " + std::to_string(max_order + 1) + " coefficients (order " +
                            std::to_string(max_order) + "), got " + std::to_string(out->size()));
    return std::nullopt;
  }
  return out;
}

std::string join(std::span<const std::string_view> names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) s += ", ";
    s += names[i];
  }
  return s;
}

void TableReader::finish(std::span<const std::string_view> expected, std::span<const std::string_view> known,
                         std::string_view unused_reason, std::string_view table_name) {
  for (const auto& [k, at] : m_table.keys()) {
    if (m_taken.contains(k)) continue;
    // Without a position (JSON) the table's path says where the key is.
    const std::string where = at.line == 0 && !m_path.empty() ? m_path + ": " : "";
    const bool is_known = std::find(known.begin(), known.end(), k) != known.end();
    if (is_known)
      m_reader.error(at, where + "key '" + k + "' is not used " + std::string(unused_reason) + "; expected one of: " +
                             join(expected));
    else
      m_reader.error(at, where + "unknown key '" + k + "' in " + std::string(table_name) + "; expected one of: " +
                             join(expected));
  }
}

}  // namespace haze::input
