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

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/base/vec3.hpp"

namespace haze::cli {

// Longest query line read, in bytes (16 MiB; a query with two order-1024 series is ~50 kB).
inline constexpr std::size_t max_query_line_bytes = std::size_t{16} << 20;

// The message of an error in query line `line_no` (1-based), in the style of every input error:
// "<stdin>:N: error: message", or "<stdin>:N:C: error: message" when the column is known.
std::string query_error(long long line_no, std::string_view message, std::uint32_t column = 0);

// One light and one medium of a query, with the segment method's name (tolerance applied).
struct SegmentSetup {
  Vec3 light_pos, axis{0, 0, 1};
  double intensity = 1, sigma_s = 0, sigma_a = 0;
  airlight::PiecewiseCosine phase = airlight::phase::isotropic();
  airlight::PiecewiseCosine distribution = airlight::distribution::isotropic();
  std::string method = "closed-form";
};

// Reads a query's "light" and "medium" objects and its optional "method" and "tol" (null:
// absent), as a query line does. Throws std::runtime_error with the message a query line
// reports after "<stdin>:N: error: ".
SegmentSetup parse_segment_setup(const nlohmann::json& light, const nlohmann::json& medium,
                                 const nlohmann::json* method, const nlohmann::json* tol);
// The segment method of that name; throws std::runtime_error ("method: ...") for a bad name.
std::unique_ptr<airlight::PiecewiseMethod> make_segment_method(const std::string& name);

// L = σs·I·A and the bound B of the mixed error (conventions §3) of the segment [t0, t1] of
// the ray eye + t·dir (dir ≠ 0, normalised inside; 0 ≤ t0 ≤ t1 ≤ +∞): exactly what a
// query line answers.
struct SegmentValue {
  double L, bound;
};
SegmentValue evaluate_segment(airlight::PiecewiseMethod& method, const SegmentSetup& setup, Vec3 eye, Vec3 dir,
                              double t0, double t1);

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
