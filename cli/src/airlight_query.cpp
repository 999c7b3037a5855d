// haze airlight: parse and evaluate one JSON query line (see airlight_query.hpp).
#include "airlight_query.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/input/diagnostics.hpp"
#include "haze/input/files.hpp"
#include "haze/input/grammar.hpp"
#include "haze/input/limits.hpp"
#include "haze/input/reader.hpp"
#include "haze/input/value.hpp"
#include "haze/methods/registry.hpp"

namespace {

using nlohmann::json;
namespace al = haze::airlight;


struct QueryError : std::runtime_error {
  explicit QueryError(const std::string& message, std::uint32_t column = 0)
      : std::runtime_error(message), column(column) {}
  std::uint32_t column;  // in the line, when known (JSON syntax errors)
};

// Rejects keys of `obj` not in `allowed`, listing every unknown key.
void check_keys(const json& obj, const std::string& where, std::initializer_list<const char*> allowed) {
  std::string unknown;
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) unknown += (unknown.empty() ? "'" : ", '") + it.key() + "'";
  }
  if (!unknown.empty()) {
    std::string expected;
    for (const char* a : allowed) expected += (expected.empty() ? "" : ", ") + std::string(a);
    throw QueryError("unknown key" + std::string(unknown.find(',') != std::string::npos ? "s " : " ") +
                     unknown + " in " + where + " (expected: " + expected + ")");
  }
}

double number(const json& v, const std::string& what) {
  if (!v.is_number()) throw QueryError(what + ": expected a number, got " + v.dump());
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw QueryError(what + ": expected a finite number");
  return x;
}

haze::Vec3 vec3(const json& v, const std::string& what) {
  if (!v.is_array() || v.size() != 3)
    throw QueryError(what + ": expected an array of 3 numbers, got " + v.dump());
  return {number(v[0], what + "[0]"), number(v[1], what + "[1]"), number(v[2], what + "[2]")};
}

// The phase function and the light distribution: input's grammar (the scenes' too), stopping at
// the first error. A {file = "..."} is relative to the current directory.
haze::input::Reader json_reader() {
  return haze::input::Reader(haze::input::Syntax::json,
                             [](haze::input::SourcePosition, std::string message) { throw QueryError(message); });
}

const haze::input::FileLoader files = [](const std::string& name, std::string& shown) {
  shown = name;
  return haze::input::read_file_limited(name, haze::input::max_file_bytes);
};

al::PiecewiseCosine parse_phase(const json& v) {
  auto reader = json_reader();
  // {"power": [...]} of a phase is the polynomial as written (README, "haze airlight").
  return haze::input::read_phase(reader, haze::input::Value(v), "medium.phase", files).value().f;
}

al::PiecewiseCosine parse_distribution(const json& v) {
  auto reader = json_reader();
  return haze::input::read_distribution(reader, haze::input::Value(v), "light.distribution", files).value().f;
}

struct Query {
  haze::Vec3 eye, dir;
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  haze::cli::SegmentSetup setup;
  json id;
};

Query parse_query(const json& q) {
  if (!q.is_object()) throw QueryError("expected a JSON object, got " + q.dump());
  check_keys(q, "query", {"eye", "dir", "t0", "t1", "light", "medium", "method", "tol", "id"});
  for (const char* req : {"eye", "dir", "light", "medium"})
    if (!q.contains(req)) throw QueryError(std::string("missing key '") + req + "'");
  Query r;
  r.eye = vec3(q["eye"], "eye");
  r.dir = vec3(q["dir"], "dir");
  if (haze::length(r.dir) == 0) throw QueryError("dir: must not be the zero vector");
  // dir is normalised by ray_light_geometry (in double-double).
  if (q.contains("t0")) r.t0 = number(q["t0"], "t0");
  if (q.contains("t1")) {
    const json& t1 = q["t1"];
    if (t1.is_string() && t1.get<std::string>() == "inf") {
      r.t1 = std::numeric_limits<double>::infinity();
    } else {
      r.t1 = number(t1, "t1");
    }
  }
  if (r.t0 < 0) throw QueryError("t0: must be ≥ 0");
  if (r.t1 < r.t0) throw QueryError("t1: must be ≥ t0 (or \"inf\")");
  r.setup = haze::cli::parse_segment_setup(q["light"], q["medium"], q.contains("method") ? &q["method"] : nullptr,
                                           q.contains("tol") ? &q["tol"] : nullptr);
  if (q.contains("id")) r.id = q["id"];
  return r;
}

// `text` if it is valid UTF-8 (so that it can be written as a JSON string), else a copy with
// every byte outside printable ASCII written as \xNN. The messages of JSON syntax errors quote
// the bytes read last, which may be any bytes of the input line.
std::string valid_utf8(const std::string& text) {
  try {
    (void)json(text).dump();
    return text;
  } catch (const json::type_error&) {
  }
  std::string out;
  for (const char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      static constexpr char hex[] = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

}  // namespace

namespace haze::cli {

std::string query_error(long long line_no, std::string_view message, std::uint32_t column) {
  return haze::input::format_error("<stdin>", {static_cast<std::uint32_t>(line_no), column}, message);
}

SegmentSetup parse_segment_setup(const json& light, const json& medium, const json* method, const json* tol) {
  SegmentSetup r;
  if (!light.is_object()) throw QueryError("light: expected an object");
  check_keys(light, "light", {"position", "axis", "intensity", "distribution"});
  if (!light.contains("position")) throw QueryError("light: missing key 'position'");
  r.light_pos = vec3(light["position"], "light.position");
  if (light.contains("axis")) {
    r.axis = vec3(light["axis"], "light.axis");
    if (haze::length(r.axis) == 0) throw QueryError("light.axis: must not be the zero vector");
    r.axis = haze::normalized(r.axis);
  }
  if (light.contains("intensity")) r.intensity = number(light["intensity"], "light.intensity");
  if (r.intensity < 0) throw QueryError("light.intensity: must be ≥ 0");
  if (light.contains("distribution")) r.distribution = parse_distribution(light["distribution"]);

  if (!medium.is_object()) throw QueryError("medium: expected an object");
  check_keys(medium, "medium", {"sigma_s", "sigma_a", "phase"});
  if (!medium.contains("sigma_s")) throw QueryError("medium: missing key 'sigma_s'");
  r.sigma_s = number(medium["sigma_s"], "medium.sigma_s");
  if (medium.contains("sigma_a")) r.sigma_a = number(medium["sigma_a"], "medium.sigma_a");
  if (r.sigma_s < 0 || r.sigma_a < 0) throw QueryError("medium: sigma_s and sigma_a must be ≥ 0");
  if (medium.contains("phase")) r.phase = parse_phase(medium["phase"]);

  if (method) {
    if (!method->is_string()) throw QueryError("method: expected a string");
    r.method = method->get<std::string>();
  }
  if (tol) {
    try {
      r.method = haze::methods::with_tolerance(r.method, number(*tol, "tol"));
    } catch (const std::invalid_argument& e) {
      throw QueryError(std::string("tol: ") + e.what());
    }
  }
  return r;
}

std::unique_ptr<airlight::PiecewiseMethod> make_segment_method(const std::string& name) {
  try {
    return haze::methods::make_piecewise_method(name);
  } catch (const std::invalid_argument& e) {
    throw QueryError(std::string("method: ") + e.what());
  }
}

SegmentValue evaluate_segment(airlight::PiecewiseMethod& method, const SegmentSetup& s, Vec3 eye, Vec3 dir,
                              double t0, double t1) {
  const auto geometry = al::ray_light_geometry(eye, dir, s.light_pos, s.axis);
  method.prepare(geometry, s.phase, s.distribution);
  const double sigma_t = s.sigma_s + s.sigma_a;
  const double scale = s.sigma_s * s.intensity;
  const double a = method.evaluate(sigma_t, t0, t1);
  const double bound = al::segment_bound(geometry, sigma_t, t0, t1, s.phase.max_abs(), s.distribution.max_abs());
  return {scale * a, scale * bound};
}

AirlightQueries::AirlightQueries() = default;
AirlightQueries::~AirlightQueries() = default;

nlohmann::ordered_json AirlightQueries::evaluate(std::string_view line, long long line_no, bool& failed) {
  failed = false;
  nlohmann::ordered_json out;  // keys in the documented order
  try {
    json q;
    try {
      q = json::parse(line.begin(), line.end());
    } catch (const json::parse_error& e) {
      throw QueryError("invalid JSON (" + std::string(e.what()).substr(std::string(e.what()).find(':') + 2) + ")",
                       static_cast<std::uint32_t>(e.byte));
    }
    const Query query = parse_query(q);
    const SegmentSetup& setup = query.setup;
    auto& method = m_methods[setup.method];
    if (!method) {
      try {
        method = make_segment_method(setup.method);
      } catch (...) {
        m_methods.erase(setup.method);
        throw;
      }
    }
    const SegmentValue v = evaluate_segment(*method, setup, query.eye, query.dir, query.t0, query.t1);
    if (!query.id.is_null()) out["id"] = query.id;
    out["L"] = v.L;
    out["terms"] = setup.phase.order() + setup.distribution.order();
    out["bound"] = v.bound;
    out["method"] = method->name();
  } catch (const QueryError& e) {
    out = nlohmann::ordered_json::object();
    out["error"] = valid_utf8(query_error(line_no, e.what(), e.column));
    failed = true;
  } catch (const std::exception& e) {
    out = nlohmann::ordered_json::object();
    out["error"] = valid_utf8(query_error(line_no, e.what()));
    failed = true;
  }
  return out;
}

}  // namespace haze::cli
