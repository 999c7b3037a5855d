#pragma once
// haze airlight, one query line at a time: the parse and evaluation of one JSON query line
// (schema in the README, "haze airlight"), separate from the stdin loop so that tests and the
// fuzzers (tests/fuzz) call exactly what the command runs.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

#include "haze/airlight/piecewise.hpp"

namespace haze::cli {

// Longest query line read, in bytes (16 MiB; a query with two order-1024 series is ~50 kB).
inline constexpr std::size_t max_query_line_bytes = std::size_t{16} << 20;

// The message of an error in query line `line_no` (1-based), in the style of every input error:
// "<stdin>:N: error: message", or "<stdin>:N:C: error: message" when the column is known.
std::string query_error(long long line_no, std::string_view message, std::uint32_t column = 0);

// Evaluates query lines, keeping one segment method per method name across lines.
class AirlightQueries {
 public:
  AirlightQueries();
  ~AirlightQueries();

  // The result line for query `line` (without its newline), numbered `line_no` (1-based) in
  // messages: {"id"?, "L", "terms", "bound", "method"} or {"error": "<stdin>:N: error: ..."}. Sets
  // `failed` for an error. Never throws for any input text.
  nlohmann::ordered_json evaluate(std::string_view line, long long line_no, bool& failed);

 private:
  std::map<std::string, std::unique_ptr<airlight::PiecewiseMethod>> m_methods;
};

}  // namespace haze::cli
