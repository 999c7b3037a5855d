#pragma once
// One view of a value read from a TOML scene (toml++) or a JSON query or file (nlohmann), so
// that the grammar of phase functions and distributions (grammar.hpp) is written once. A JSON
// value has no position (SourcePosition{0, 0}); a TOML value has its line and column.
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>
#include <toml++/toml.h>

#include "haze/input/diagnostics.hpp"

namespace haze::input {

class Value {
 public:
  explicit Value(const toml::node& n) : m_toml(&n) {}
  explicit Value(const nlohmann::json& j) : m_json(&j) {}

  bool is_string() const;
  bool is_integer() const;
  bool is_table() const;  // a TOML table or a JSON object
  bool is_array() const;
  // The string (is_string()).
  std::string string() const;
  // The value of an integer or floating-point number; nullopt for anything else.
  std::optional<double> number() const;
  // The value of an integer (is_integer()).
  long long integer() const;
  // Elements of an array.
  std::size_t size() const;
  Value at(std::size_t i) const;
  // A table's value at `key`, or nullopt.
  std::optional<Value> get(std::string_view key) const;
  // A table's keys in order, each with the position of the key.
  std::vector<std::pair<std::string, SourcePosition>> keys() const;
  // Where the value starts.
  SourcePosition position() const;
  // "a string", "an array of 2 values", ... for "got ..." in messages.
  std::string describe() const;

 private:
  const toml::node* m_toml = nullptr;
  const nlohmann::json* m_json = nullptr;
};

}  // namespace haze::input
