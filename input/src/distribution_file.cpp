#include "haze/input/distribution_file.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>

#include "haze/input/limits.hpp"
#include "haze/input/parse_error.hpp"

namespace haze::input {

namespace {

// The light's "intensity": {"watt_per_sr": number, "candela": number (optional)}, or none at all
// (watt_per_sr stays −1: the scene gives the intensity).
void read_intensity(const nlohmann::json& j, const std::string& path, DistributionFile& d) {
  const auto i = j.find("intensity");
  if (i == j.end()) {
    d.watt_per_sr = -1;
    return;
  }
  if (!i->is_object() || !i->contains("watt_per_sr") || !(*i)["watt_per_sr"].is_number())
    throw ParseError(path, 0, 0, "expected \"intensity\": {\"watt_per_sr\": number} got " +
                                     (i == j.end() ? std::string("none") : "'" + quote_for_message(i->dump()) + "'"));
  d.watt_per_sr = (*i)["watt_per_sr"].get<double>();
  if (i->contains("candela")) {
    if (!(*i)["candela"].is_number())
      throw ParseError(path, 0, 0, "expected \"candela\": number in \"intensity\" got '" +
                                       quote_for_message((*i)["candela"].dump()) + "'");
    d.candela = (*i)["candela"].get<double>();
  }
}

}  // namespace

DistributionFile parse_distribution_file(std::string_view bytes, const std::string& path, DistributionKind expect) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(bytes);
  } catch (const nlohmann::json::parse_error& e) {
    // Byte offset to line:column.
    const std::size_t at = std::min<std::size_t>(e.byte == 0 ? 0 : e.byte - 1, bytes.size());
    int line = 1, col = 1;
    for (std::size_t i = 0; i < at; ++i) {
      if (bytes[i] == '\n') { ++line; col = 1; } else { ++col; }
    }
    throw ParseError(path, line, col, "expected a JSON distribution file got a JSON syntax error");
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond the range of a double ("1e999"; found by fuzzing, it escaped as
    // out_of_range). nlohmann gives no position for it.
    throw ParseError(path, 0, 0, "expected JSON numbers within the range of a double got '" +
                                     quote_for_message(e.what()) + "'");
  }
  // Every field's type is checked before it is read: nlohmann's value() and get() throw their own
  // type_error for a field of another type (found by fuzzing: "kind": 0 escaped as type_error).
  if (!j.is_object()) throw ParseError(path, 0, 0, "expected a JSON object got '" + quote_for_message(j.dump()) + "'");
  DistributionFile d;
  const std::string kind = j.contains("kind") && j["kind"].is_string() ? j["kind"].get<std::string>() : "";
  if (expect != DistributionKind::any) {
    const char* want = expect == DistributionKind::phase ? "phase_function" : "light_distribution";
    if (kind != want)
      throw ParseError(path, 0, 0, std::string("expected a file written by haze fit with \"kind\": \"") + want +
                                       "\" got '" + quote_for_message(kind) + "'");
  } else if (kind != "light_distribution" && kind != "phase_function") {
    throw ParseError(path, 0, 0, "expected \"kind\": \"light_distribution\" or \"phase_function\" got '" +
                                     quote_for_message(kind) + "'");
  }
  d.phase = kind == "phase_function";
  if (!d.phase && j.contains("form") && j["form"] == "compact") {
    // {"pieces": [{"from", "to", "legendre"}, ...]}
    if (!j.contains("pieces") || !j["pieces"].is_array() || j["pieces"].empty())
      throw ParseError(path, 0, 0, "expected a non-empty array \"pieces\" in a compact file got none");
    for (const auto& piece : j["pieces"]) {
      if (!piece.is_object() || !piece.contains("from") || !piece.contains("to") || !piece.contains("legendre") ||
          !piece["from"].is_number() || !piece["to"].is_number() || !piece["legendre"].is_array() ||
          piece["legendre"].empty() ||
          piece["legendre"].size() > static_cast<std::size_t>(max_order) + 1)
        throw ParseError(path, 0, 0, "expected pieces {\"from\": number, \"to\": number, \"legendre\": [numbers]} got '" +
                                         quote_for_message(piece.dump()) + "'");
      DistributionFile::Piece p;
      p.from = piece["from"].get<double>();
      p.to = piece["to"].get<double>();
      if (!(p.from >= -1 && p.from < p.to && p.to <= 1))
        throw ParseError(path, 0, 0, "expected a piece with -1 <= from < to <= 1 got '" + quote_for_message(piece.dump()) + "'");
      for (const auto& v : piece["legendre"]) {
        if (!v.is_number())
          throw ParseError(path, 0, 0, "expected numbers in \"legendre\" of a piece got '" + quote_for_message(v.dump()) + "'");
        p.legendre.push_back(v.get<double>());
      }
      d.pieces.push_back(std::move(p));
    }
    read_intensity(j, path, d);
    return d;
  }
  if (!d.phase && j.contains("form") && j["form"] == "spherical") {
    // {"degree": N, "spherical_a": [(N + 1)² numbers]}
    if (!j.contains("degree") || !j["degree"].is_number_integer() || j["degree"].get<long long>() < 0 ||
        j["degree"].get<long long>() > max_spherical_degree)
      throw ParseError(path, 0, 0, "expected \"degree\": an integer in [0, " + std::to_string(max_spherical_degree) +
                                       "] in a spherical file got " +
                                       (j.contains("degree") ? "'" + quote_for_message(j["degree"].dump()) + "'" : std::string("none")));
    const int n = static_cast<int>(j["degree"].get<long long>());
    const std::size_t want = static_cast<std::size_t>(n + 1) * static_cast<std::size_t>(n + 1);
    if (!j.contains("spherical_a") || !j["spherical_a"].is_array() || j["spherical_a"].size() != want)
      throw ParseError(path, 0, 0, "expected \"spherical_a\": an array of " + std::to_string(want) +
                                       " numbers ((degree + 1)^2) got " +
                                       (j.contains("spherical_a") && j["spherical_a"].is_array()
                                            ? std::to_string(j["spherical_a"].size()) + " values"
                                            : std::string("none")));
    for (const auto& v : j["spherical_a"]) {
      if (!v.is_number())
        throw ParseError(path, 0, 0, "expected numbers in \"spherical_a\" got '" + quote_for_message(v.dump()) + "'");
      d.spherical.push_back(v.get<double>());
    }
    d.spherical_degree = n;
    read_intensity(j, path, d);
    return d;
  }
  const char* key = d.phase ? "legendre_a" : "legendre_b";
  if (!j.contains(key) || !j[key].is_array() || j[key].empty())
    throw ParseError(path, 0, 0, std::string("expected a non-empty array \"") + key + "\" got none");
  if (j[key].size() > static_cast<std::size_t>(max_order) + 1)
    throw ParseError(path, 0, 0, std::string("expected at most ") + std::to_string(max_order + 1) +
                                     " values in \"" + key + "\" (order " + std::to_string(max_order) +
                                     ") got " + std::to_string(j[key].size()));
  for (const auto& v : j[key]) {
    if (!v.is_number()) throw ParseError(path, 0, 0, std::string("expected numbers in \"") + key + "\" got '" + quote_for_message(v.dump()) + "'");
    d.legendre.push_back(v.get<double>());
  }
  if (d.phase) {
    d.watt_per_sr = 1.0 / (4 * std::numbers::pi);
  } else {
    read_intensity(j, path, d);
  }
  return d;
}

airlight::PiecewiseCosine to_piecewise_cosine(const DistributionFile& d) {
  if (d.spherical_degree >= 0)
    throw std::invalid_argument("to_piecewise_cosine: a spherical (asymmetric) distribution; use to_spherical_harmonics");
  if (d.pieces.empty()) return airlight::PiecewiseCosine(to_cosine_polynomial(d));
  std::vector<airlight::CosinePiece> pieces;
  for (const DistributionFile::Piece& p : d.pieces)
    pieces.push_back({p.from, p.to, airlight::CosinePolynomial::from_legendre(p.legendre)});
  return airlight::PiecewiseCosine::from_pieces(std::move(pieces));
}

airlight::CosinePolynomial to_cosine_polynomial(const DistributionFile& d) {
  if (!d.pieces.empty())
    throw std::invalid_argument("to_cosine_polynomial: a compact (piecewise) distribution; use to_piecewise_cosine");
  if (d.spherical_degree >= 0)
    throw std::invalid_argument("to_cosine_polynomial: a spherical (asymmetric) distribution; use to_spherical_harmonics");
  return d.phase ? airlight::phase::legendre(d.legendre) : airlight::distribution::legendre(d.legendre);
}

}  // namespace haze::input

namespace haze::input {

airlight::SphericalHarmonics to_spherical_harmonics(const DistributionFile& d) {
  if (d.phase) throw std::invalid_argument("to_spherical_harmonics: a phase function");
  if (!d.pieces.empty())
    throw std::invalid_argument("to_spherical_harmonics: a compact (piecewise) distribution");
  if (d.spherical_degree >= 0) return airlight::SphericalHarmonics::from_coefficients(d.spherical);
  return airlight::SphericalHarmonics::zonal(d.legendre);
}

}  // namespace haze::input
