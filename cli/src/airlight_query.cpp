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
#include "haze/input/limits.hpp"
#include "haze/methods/registry.hpp"

namespace {

using nlohmann::json;
namespace al = haze::airlight;

// Highest polynomial order a query may ask for (each of phase and light).
constexpr int max_order = haze::input::max_order;

struct QueryError : std::runtime_error {
  using std::runtime_error::runtime_error;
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

al::Vec3 vec3(const json& v, const std::string& what) {
  if (!v.is_array() || v.size() != 3)
    throw QueryError(what + ": expected an array of 3 numbers, got " + v.dump());
  return {number(v[0], what + "[0]"), number(v[1], what + "[1]"), number(v[2], what + "[2]")};
}

std::vector<double> coefficients(const json& v, const std::string& what) {
  if (!v.is_array() || v.empty())
    throw QueryError(what + ": expected a non-empty array of numbers, got " + v.dump());
  if (static_cast<int>(v.size()) > max_order + 1)
    throw QueryError(what + ": order " + std::to_string(v.size() - 1) + " exceeds the limit " +
                     std::to_string(max_order));
  std::vector<double> c;
  for (std::size_t i = 0; i < v.size(); ++i) c.push_back(number(v[i], what + "[" + std::to_string(i) + "]"));
  return c;
}

int integer(const json& v, const std::string& what, int lo, int hi) {
  if (!v.is_number_integer()) throw QueryError(what + ": expected an integer, got " + v.dump());
  const long long n = v.get<long long>();
  if (n < lo || n > hi)
    throw QueryError(what + ": " + std::to_string(n) + " is outside [" + std::to_string(lo) + ", " +
                     std::to_string(hi) + "]");
  return static_cast<int>(n);
}

// The polynomial of an object holding "legendre" (phase: (1/4π) Σ a_n P_n, light: Σ b_n P_n)
// or else "power" (as written).
al::CosinePolynomial legendre_or_power(const json& v, const std::string& w, bool is_phase) {
  if (v.contains("legendre")) {
    const auto c = coefficients(v["legendre"], w + ".legendre");
    return is_phase ? al::phase::legendre(c) : al::distribution::legendre(c);
  }
  return al::CosinePolynomial::from_power(coefficients(v["power"], w + ".power"));
}

// {"pieces":[{"from":c0,"to":c1,"legendre":[...]} | {..,"power":[...]}, ...]}; `legendre`
// means the phase convention (1/4π) Σ a_n P_n for a phase, Σ b_n P_n for a light.
al::PiecewiseCosine parse_pieces(const json& v, const std::string& w, bool is_phase) {
  if (!v.is_array() || v.empty()) throw QueryError(w + ": expected a non-empty array of pieces");
  std::vector<al::CosinePiece> pieces;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string wi = w + "[" + std::to_string(i) + "]";
    const json& p = v[i];
    if (!p.is_object()) throw QueryError(wi + ": expected an object");
    check_keys(p, wi, {"from", "to", "legendre", "power"});
    if (!p.contains("from") || !p.contains("to")) throw QueryError(wi + ": needs 'from' and 'to'");
    if (p.contains("legendre") == p.contains("power"))
      throw QueryError(wi + ": needs exactly one of 'legendre' or 'power'");
    al::CosinePiece piece;
    piece.from = number(p["from"], wi + ".from");
    piece.to = number(p["to"], wi + ".to");
    piece.poly = legendre_or_power(p, wi, is_phase);
    pieces.push_back(std::move(piece));
  }
  try {
    return al::PiecewiseCosine::from_pieces(std::move(pieces));
  } catch (const std::invalid_argument& e) {
    throw QueryError(w + ": " + e.what());
  }
}

// The forms phases and lights share: {"pieces":[...]}, {"legendre":[...]}, {"power":[...]},
// each alone in its object; nullopt when v has none of these keys.
std::optional<al::PiecewiseCosine> common_form(const json& v, const std::string& w, bool is_phase) {
  if (v.contains("pieces")) {
    check_keys(v, w, {"pieces"});
    return parse_pieces(v["pieces"], w + ".pieces", is_phase);
  }
  for (const char* key : {"legendre", "power"})
    if (v.contains(key)) {
      check_keys(v, w, {key});
      return al::PiecewiseCosine(legendre_or_power(v, w, is_phase));
    }
  return std::nullopt;
}

al::PiecewiseCosine parse_phase(const json& v) {
  const std::string w = "medium.phase";
  if (v.is_string()) {
    const auto s = v.get<std::string>();
    if (s == "isotropic") return al::phase::isotropic();
    if (s == "rayleigh") return al::phase::rayleigh();
    if (s == "hazy-mie") return al::phase::hazy_mie();
    if (s == "murky-mie") return al::phase::murky_mie();
    throw QueryError(w + ": unknown phase function '" + s +
                     "' (expected isotropic, rayleigh, hazy-mie, murky-mie or an object)");
  }
  if (!v.is_object())
    throw QueryError(w + ": expected a name or an object, got " + v.dump());
  if (auto form = common_form(v, w, true)) return *form;
  if (v.contains("hg")) {
    check_keys(v, w, {"hg", "order", "tol"});
    const double g = number(v["hg"], w + ".hg");
    if (!(g > -1 && g < 1)) throw QueryError(w + ".hg: expected -1 < g < 1");
    if (v.contains("order") == v.contains("tol"))
      throw QueryError(w + ": a Henyey-Greenstein phase needs exactly one of 'order' or 'tol'");
    if (v.contains("order"))
      return al::phase::henyey_greenstein(g, integer(v["order"], w + ".order", 0, max_order));
    const double tol = number(v["tol"], w + ".tol");
    if (!(tol > 0)) throw QueryError(w + ".tol: expected a positive tolerance");
    return al::phase::henyey_greenstein_tol(g, tol, max_order);
  }
  throw QueryError(w + ": expected one of the keys legendre, power, hg, pieces");
}

al::PiecewiseCosine parse_distribution(const json& v) {
  const std::string w = "light.distribution";
  if (v.is_string()) {
    if (v.get<std::string>() == "isotropic") return al::distribution::isotropic();
    if (v.get<std::string>() == "light-ball") return al::distribution::light_ball();
    throw QueryError(w + ": unknown distribution '" + v.get<std::string>() +
                     "' (expected isotropic, light-ball or an object)");
  }
  if (!v.is_object()) throw QueryError(w + ": expected a name or an object, got " + v.dump());
  if (auto form = common_form(v, w, false)) return *form;
  if (v.contains("spot")) {
    check_keys(v, w, {"spot", "cutoff"});
    const int n = integer(v["spot"], w + ".spot", 0, max_order);
    if (v.contains("cutoff")) {
      // ς^n on [cutoff, 1], zero below: one-sided (cutoff 0) or a sharp cone.
      const double c = number(v["cutoff"], w + ".cutoff");
      if (!(c >= -1 && c < 1)) throw QueryError(w + ".cutoff: expected -1 ≤ cutoff < 1");
      return al::distribution::compact_spot(n, c);
    }
    if (n % 2 != 0)
      throw QueryError(w + ".spot: the exponent must be even (cos^n with odd n is negative behind the light; add \"cutoff\":0 for a one-sided spot)");
    return al::distribution::spot(n);
  }
  throw QueryError(w + ": expected one of the keys legendre, power, spot, pieces");
}

struct Query {
  al::Vec3 eye, dir, light_pos, axis{0, 0, 1};
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  double intensity = 1, sigma_s = 0, sigma_a = 0;
  al::PiecewiseCosine phase = al::phase::isotropic();
  al::PiecewiseCosine distribution = al::distribution::isotropic();
  std::string method = "closed-form";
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
  if (al::length(r.dir) == 0) throw QueryError("dir: must not be the zero vector");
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

  const json& light = q["light"];
  if (!light.is_object()) throw QueryError("light: expected an object");
  check_keys(light, "light", {"position", "axis", "intensity", "distribution"});
  if (!light.contains("position")) throw QueryError("light: missing key 'position'");
  r.light_pos = vec3(light["position"], "light.position");
  if (light.contains("axis")) {
    r.axis = vec3(light["axis"], "light.axis");
    if (al::length(r.axis) == 0) throw QueryError("light.axis: must not be the zero vector");
    r.axis = al::normalized(r.axis);
  }
  if (light.contains("intensity")) r.intensity = number(light["intensity"], "light.intensity");
  if (r.intensity < 0) throw QueryError("light.intensity: must be ≥ 0");
  if (light.contains("distribution")) r.distribution = parse_distribution(light["distribution"]);

  const json& medium = q["medium"];
  if (!medium.is_object()) throw QueryError("medium: expected an object");
  check_keys(medium, "medium", {"sigma_s", "sigma_a", "phase"});
  if (!medium.contains("sigma_s")) throw QueryError("medium: missing key 'sigma_s'");
  r.sigma_s = number(medium["sigma_s"], "medium.sigma_s");
  if (medium.contains("sigma_a")) r.sigma_a = number(medium["sigma_a"], "medium.sigma_a");
  if (r.sigma_s < 0 || r.sigma_a < 0) throw QueryError("medium: sigma_s and sigma_a must be ≥ 0");
  if (medium.contains("phase")) r.phase = parse_phase(medium["phase"]);

  if (q.contains("method")) {
    if (!q["method"].is_string()) throw QueryError("method: expected a string");
    r.method = q["method"].get<std::string>();
  }
  if (q.contains("tol")) {
    try {
      r.method = haze::methods::with_tolerance(r.method, number(q["tol"], "tol"));
    } catch (const std::invalid_argument& e) {
      throw QueryError(std::string("tol: ") + e.what());
    }
  }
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
      throw QueryError("column " + std::to_string(e.byte) + ": invalid JSON (" +
                       std::string(e.what()).substr(std::string(e.what()).find(':') + 2) + ")");
    }
    const Query query = parse_query(q);
    auto& method = m_methods[query.method];
    if (!method) {
      try {
        method = haze::methods::make_piecewise_method(query.method);
      } catch (const std::invalid_argument& e) {
        m_methods.erase(query.method);
        throw QueryError(std::string("method: ") + e.what());
      }
    }
    const auto geometry = al::ray_light_geometry(query.eye, query.dir, query.light_pos, query.axis);
    method->prepare(geometry, query.phase, query.distribution);
    const double sigma_t = query.sigma_s + query.sigma_a;
    const double scale = query.sigma_s * query.intensity;
    const double a = method->evaluate(sigma_t, query.t0, query.t1);
    const double bound = al::segment_bound(geometry, sigma_t, query.t0, query.t1,
                                           query.phase.max_abs(), query.distribution.max_abs());
    if (!query.id.is_null()) out["id"] = query.id;
    out["L"] = scale * a;
    out["terms"] = query.phase.order() + query.distribution.order();
    out["bound"] = scale * bound;
    out["method"] = method->name();
  } catch (const std::exception& e) {
    out = nlohmann::ordered_json::object();
    out["error"] = valid_utf8("line " + std::to_string(line_no) + ": " + e.what());
    failed = true;
  }
  return out;
}

}  // namespace haze::cli
