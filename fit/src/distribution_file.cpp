#include "haze/fit/distribution_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <unistd.h>

#include "haze/fit/parse_error.hpp"

namespace haze::fit {

std::string distribution_json(const FitResult& fit, const DistributionInfo& info) {
  nlohmann::ordered_json j;
  j["format"] = "haze distribution";
  j["version"] = 1;
  j["kind"] = info.phase ? "phase_function" : "light_distribution";
  j["source"] = {{"file", info.source_file}, {"format", info.source_format}};
  if (info.phase) {
    j["definition"] = "Phi(mu) = (1/(4 pi)) sum_n a_n P_n(mu), a_0 = 1, mu = +1 forward, integral over the sphere 1";
    j["order"] = fit.order;
    j["legendre_a"] = fit.legendre;
    j["table_integral"] = fit.data_integral;
  } else if (fit.compact) {
    j["form"] = "compact";
    j["definition"] = "radiant intensity I * D(s), D(s) = sum_n c_n P_n(s) for from <= s <= to of a piece, 0 "
                      "where no piece covers s, s = cosine from the light's axis (type C gamma = 0); the mean of "
                      "D over the sphere is 1, flux = 4 pi I";
    j["intensity"] = {{"candela", fit.scale},
                      {"watt_per_sr", fit.scale / luminous_efficacy_lm_per_w},
                      {"luminous_efficacy_lm_per_w", luminous_efficacy_lm_per_w},
                      {"flux_lm", 4 * std::numbers::pi * fit.scale},
                      {"peak_candela", info.peak_candela}};
    j["order"] = fit.order;
    j["pieces"] = nlohmann::ordered_json::array(
        {{{"from", fit.piece_from}, {"to", fit.piece_to}, {"legendre", fit.legendre}}});
    j["pieces_mapped"] = nlohmann::ordered_json::array(
        {{{"from", fit.piece_from},
          {"to", fit.piece_to},
          {"variable", "t = (2 s - from - to) / (to - from)"},
          {"legendre_t", fit.legendre_mapped}}});
    j["piece_gamma_deg"] = {std::acos(fit.piece_to) * 180 / std::numbers::pi,
                            std::acos(fit.piece_from) * 180 / std::numbers::pi};
    j["asymmetry"] = info.asymmetry;
  } else {
    j["form"] = "legendre";
    j["definition"] = "radiant intensity I * D(s), D(s) = sum_n b_n P_n(s), s = cosine from the light's axis "
                      "(type C gamma = 0), b_0 = 1, flux = 4 pi I b_0";
    j["intensity"] = {{"candela", fit.scale},
                      {"watt_per_sr", fit.scale / luminous_efficacy_lm_per_w},
                      {"luminous_efficacy_lm_per_w", luminous_efficacy_lm_per_w},
                      {"flux_lm", 4 * std::numbers::pi * fit.scale * fit.legendre[0]},
                      {"peak_candela", info.peak_candela}};
    j["order"] = fit.order;
    j["legendre_b"] = fit.legendre;
    j["asymmetry"] = info.asymmetry;
  }
  j["fit"] = {{"met_tolerance", fit.met_tolerance},
              {"tolerance", info.options.tolerance},
              {"min_tolerance", info.options.min_tolerance},
              {"max_order", info.options.max_order},
              {"forced_order", info.options.order},
              {"robust", info.options.robust},
              {"rms_error", fit.rms_error},
              {"max_error", fit.max_error},
              {"rms_error_sphere", fit.rms_error_sphere},
              {"flux_error", fit.flux_error},
              {"min_over_peak", fit.min_over_peak},
              {"min_over_peak_before_lift", fit.min_before_lift},
              {"weights", fit.weight_rule},
              {"orders_tried", fit.orders_tried},
              {"seconds", info.seconds}};
  if (fit.compact) j["fit"]["conversion_error"] = fit.conversion_error;
  if (const FitResult* a = info.alternative) {
    nlohmann::ordered_json alt = {{"form", a->compact ? "compact" : "legendre"},
                                  {"order", a->order},
                                  {"terms", a->order + 1},
                                  {"met_tolerance", a->met_tolerance},
                                  {"rms_error", a->rms_error},
                                  {"max_error", a->max_error},
                                  {"flux_error", a->flux_error},
                                  {"min_over_peak", a->min_over_peak}};
    if (a->compact) alt["piece"] = {a->piece_from, a->piece_to};
    j["alternative"] = alt;
  }
  return j.dump(1) + "\n";
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    out << text;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write " + tmp + ": " + std::strerror(errno));
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + reason);
  }
}

namespace {

// The light's "intensity": {"watt_per_sr": number, "candela": number (optional)}.
void read_intensity(const nlohmann::json& j, const std::string& path, DistributionFile& d) {
  const auto i = j.find("intensity");
  if (i == j.end() || !i->is_object() || !i->contains("watt_per_sr") || !(*i)["watt_per_sr"].is_number())
    throw ParseError(path, 1, 1, "expected \"intensity\": {\"watt_per_sr\": number} got " +
                                     (i == j.end() ? std::string("none") : "'" + quote_for_message(i->dump()) + "'"));
  d.watt_per_sr = (*i)["watt_per_sr"].get<double>();
  if (i->contains("candela")) {
    if (!(*i)["candela"].is_number())
      throw ParseError(path, 1, 1, "expected \"candela\": number in \"intensity\" got '" +
                                       quote_for_message((*i)["candela"].dump()) + "'");
    d.candela = (*i)["candela"].get<double>();
  }
}

}  // namespace

DistributionFile read_distribution_file(const std::string& path) {
  return parse_distribution_file(read_file_bytes(path), path);
}

DistributionFile parse_distribution_file(std::string_view bytes, const std::string& path) {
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
    throw ParseError(path, 1, 1, "expected JSON numbers within the range of a double got '" +
                                     quote_for_message(e.what()) + "'");
  }
  // Every field's type is checked before it is read: nlohmann's value() and get() throw their own
  // type_error for a field of another type (found by fuzzing: "kind": 0 escaped as type_error).
  if (!j.is_object()) throw ParseError(path, 1, 1, "expected a JSON object got '" + quote_for_message(j.dump()) + "'");
  DistributionFile d;
  const std::string kind = j.contains("kind") && j["kind"].is_string() ? j["kind"].get<std::string>() : "";
  if (kind != "light_distribution" && kind != "phase_function")
    throw ParseError(path, 1, 1, "expected \"kind\": \"light_distribution\" or \"phase_function\" got '" +
                                     quote_for_message(kind) + "'");
  d.phase = kind == "phase_function";
  if (!d.phase && j.contains("form") && j["form"] == "compact") {
    // {"pieces": [{"from", "to", "legendre"}, ...]}
    if (!j.contains("pieces") || !j["pieces"].is_array() || j["pieces"].empty())
      throw ParseError(path, 1, 1, "expected a non-empty array \"pieces\" in a compact file got none");
    for (const auto& piece : j["pieces"]) {
      if (!piece.is_object() || !piece.contains("from") || !piece.contains("to") || !piece.contains("legendre") ||
          !piece["from"].is_number() || !piece["to"].is_number() || !piece["legendre"].is_array() ||
          piece["legendre"].empty() ||
          piece["legendre"].size() > static_cast<std::size_t>(max_distribution_order) + 1)
        throw ParseError(path, 1, 1, "expected pieces {\"from\": number, \"to\": number, \"legendre\": [numbers]} got '" +
                                         quote_for_message(piece.dump()) + "'");
      DistributionFile::Piece p;
      p.from = piece["from"].get<double>();
      p.to = piece["to"].get<double>();
      if (!(p.from >= -1 && p.from < p.to && p.to <= 1))
        throw ParseError(path, 1, 1, "expected a piece with -1 <= from < to <= 1 got '" + quote_for_message(piece.dump()) + "'");
      for (const auto& v : piece["legendre"]) {
        if (!v.is_number())
          throw ParseError(path, 1, 1, "expected numbers in \"legendre\" of a piece got '" + quote_for_message(v.dump()) + "'");
        p.legendre.push_back(v.get<double>());
      }
      d.pieces.push_back(std::move(p));
    }
    read_intensity(j, path, d);
    return d;
  }
  const char* key = d.phase ? "legendre_a" : "legendre_b";
  if (!j.contains(key) || !j[key].is_array() || j[key].empty())
    throw ParseError(path, 1, 1, std::string("expected a non-empty array \"") + key + "\" got none");
  if (j[key].size() > static_cast<std::size_t>(max_distribution_order) + 1)
    throw ParseError(path, 1, 1, std::string("expected at most ") + std::to_string(max_distribution_order + 1) +
                                     " values in \"" + key + "\" (order " + std::to_string(max_distribution_order) +
                                     ") got " + std::to_string(j[key].size()));
  for (const auto& v : j[key]) {
    if (!v.is_number()) throw ParseError(path, 1, 1, std::string("expected numbers in \"") + key + "\" got '" + quote_for_message(v.dump()) + "'");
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
  if (d.pieces.empty()) return airlight::PiecewiseCosine(to_cosine_polynomial(d));
  std::vector<airlight::CosinePiece> pieces;
  for (const DistributionFile::Piece& p : d.pieces)
    pieces.push_back({p.from, p.to, airlight::CosinePolynomial::from_legendre(p.legendre)});
  return airlight::PiecewiseCosine::from_pieces(std::move(pieces));
}

airlight::CosinePolynomial to_cosine_polynomial(const DistributionFile& d) {
  if (!d.pieces.empty())
    throw std::invalid_argument("to_cosine_polynomial: a compact (piecewise) distribution; use to_piecewise_cosine");
  std::vector<double> c = d.legendre;
  if (d.phase)
    for (double& v : c) v /= 4 * std::numbers::pi;
  return airlight::CosinePolynomial::from_legendre(c);
}

}  // namespace haze::fit
