#include "haze/fit/distribution_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <algorithm>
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

std::string distribution_json(const SphericalFitResult& fit, const DistributionInfo& info) {
  nlohmann::ordered_json j;
  j["format"] = "haze distribution";
  j["version"] = 1;
  j["kind"] = "light_distribution";
  j["source"] = {{"file", info.source_file}, {"format", info.source_format}};
  j["form"] = "spherical";
  j["definition"] =
      "radiant intensity I * D(w), D = sum_{l=0..N} sum_{m=-l..l} a_lm Y_lm(gamma, C), "
      "Y_lm = S_l^|m|(cos gamma) * (cos(m C) for m >= 0, sin(|m| C) for m < 0), S_l^m the Schmidt "
      "semi-normalised associated Legendre functions (S_l^0 = P_l, no Condon-Shortley phase); gamma, C "
      "the type C angles of the light frame: gamma from the light's axis, C from its c0 direction (the C = 0 "
      "plane), C = 90 deg at c0 x axis; spherical_a lists a_00, a_1-1, a_10, a_11, a_2-2, ... "
      "(index l^2 + l + m); a_00 = 1, flux = 4 pi I";
  j["intensity"] = {{"candela", fit.scale},
                    {"watt_per_sr", fit.scale / luminous_efficacy_lm_per_w},
                    {"luminous_efficacy_lm_per_w", luminous_efficacy_lm_per_w},
                    {"flux_lm", 4 * std::numbers::pi * fit.scale},
                    {"peak_candela", info.peak_candela}};
  j["photometric_type"] = info.photometric_type;
  j["degree"] = fit.degree;
  j["spherical_a"] = fit.shape.coefficients();
  if (info.asymmetry >= 0) j["asymmetry"] = info.asymmetry;
  else j["asymmetry"] = nullptr;  // type B/A: no azimuthal average about the light's axis
  j["fit"] = {{"met_tolerance", fit.met_tolerance},
              {"tolerance", info.options.tolerance},
              {"min_tolerance", info.options.min_tolerance},
              {"max_degree", std::min(info.options.max_order, max_spherical_degree)},
              {"forced_degree", info.options.order},
              {"rms_error", fit.rms_error},
              {"max_error", fit.max_error},
              {"max_error_at_deg", {{"C", fit.max_error_c_deg}, {"gamma", fit.max_error_gamma_deg}}},
              {"flux_error", fit.flux_error},
              {"min_over_peak", fit.min_over_peak},
              {"min_over_peak_before_lift", fit.min_before_lift},
              {"degrees_tried", fit.degrees_tried},
              {"seconds", info.seconds}};
  if (const FitResult* a = info.alternative)
    j["alternative"] = {{"form", a->compact ? "compact" : "legendre"},
                        {"order", a->order},
                        {"met_tolerance", a->met_tolerance},
                        {"rms_error_of_average", a->rms_error}};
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

DistributionFile read_distribution_file(const std::string& path) {
  return parse_distribution_file(read_file_bytes(path), path);
}

}  // namespace haze::fit
