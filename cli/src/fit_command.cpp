// haze fit: a Legendre light distribution (or phase function) fitted to a measured profile and
// written as a distribution file (see haze/fit/distribution_file.hpp for its contents).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "command.hpp"
#include "haze/fit/distribution_file.hpp"
#include "haze/fit/fit.hpp"
#include "haze/fit/parse_error.hpp"
#include "haze/fit/plot.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/spherical_fit.hpp"
#include "haze/fit/symmetric.hpp"

namespace {

struct Options {
  std::string profile, output, plot;
  haze::fit::FitOptions fit;
  bool phase = false;
  double asymmetry_warning = 0.1;
  double tilt_deg = 0;            // luminaire tilt for IES TILT=INCLUDE factors
  std::string form = "legendre";  // legendre | compact | auto
  haze::fit::CompactOptions compact;
};

// The spherical form: every C-plane (haze/fit/spherical_fit.hpp).
int run_spherical(const Options& o, const haze::fit::Photometry& p, haze::fit::DistributionInfo info) {
  using namespace haze::fit;
  if (o.fit.robust) {
    std::fprintf(stderr, "haze fit: error: --robust is not supported by the spherical form\n");
    return haze::cli::exit_usage;
  }
  const SphereGrid grid = sphere_grid(p);
  double peak = 0;
  for (const auto& plane : grid.value)
    for (double v : plane) peak = std::max(peak, v);
  info.peak_candela = peak;
  const auto t0 = std::chrono::steady_clock::now();
  SphericalFitResult fit;
  try {
    fit = fit_spherical(grid, o.fit);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "haze fit: error: %s: %s\n", o.profile.c_str(), e.what());
    return haze::cli::exit_failure;
  }
  info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  try {
    write_file_atomically(o.output, distribution_json(fit, info));
    if (!o.plot.empty()) write_spherical_plot(o.plot, grid, fit, o.profile);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "haze fit: error: %s\n", e.what());
    return haze::cli::exit_failure;
  }
  if (!fit.met_tolerance && o.fit.order < 0)
    std::fprintf(stderr, "haze fit: warning: %s: tolerance %g not met up to degree %d\n", o.profile.c_str(),
                 o.fit.tolerance, fit.degree);
  // Where the largest error is, in the file's own angles.
  char where[96];
  {
    const double c = fit.max_error_c_deg > 180 ? fit.max_error_c_deg - 360 : fit.max_error_c_deg;
    const double polar = 90 - fit.max_error_gamma_deg;
    if (p.type == PhotometricType::b) std::snprintf(where, sizeof where, "H=%g V=%g", polar, c);
    else if (p.type == PhotometricType::a) std::snprintf(where, sizeof where, "H=%g V=%g", c, polar);
    else std::snprintf(where, sizeof where, "C=%g gamma=%g", fit.max_error_c_deg, fit.max_error_gamma_deg);
  }
  char asym[48] = "";
  if (info.asymmetry >= 0) std::snprintf(asym, sizeof asym, ", asymmetry %.1f%%", 100 * info.asymmetry);
  std::printf("%s: spherical degree %d (type %s%s), rms %.3g%%, max %.3g%% of peak at %s, "
              "flux error %.1e, min/peak %.1e (before lift %.1e), %.3f s -> %s\n",
              o.profile.c_str(), fit.degree, info.photometric_type.c_str(), asym, 100 * fit.rms_error,
              100 * fit.max_error, where, fit.flux_error, fit.min_over_peak,
              fit.min_before_lift, info.seconds, o.output.c_str());
  return haze::cli::exit_ok;
}

int run(const Options& o) {
  using namespace haze::fit;
  DistributionInfo info;
  info.source_file = o.profile;
  info.phase = o.phase;
  info.options = o.fit;
  SymmetricProfile profile;
  Photometry photometry;
  bool spherical = o.form == "spherical";
  try {
    if (o.phase) {
      profile = parse_phase_table(read_file_bytes(o.profile), o.profile);
      info.source_format = "CSV phase table";
    } else {
      photometry = read_profile(o.profile, o.tilt_deg);
      const Photometry& p = photometry;
      for (const std::string& note : p.notes) std::fprintf(stderr, "haze fit: note: %s: %s\n", o.profile.c_str(), note.c_str());
      profile = azimuthal_average(p);
      info.source_format = p.format;
      info.asymmetry = profile.asymmetry;
      info.photometric_type = p.type == PhotometricType::b ? "B" : p.type == PhotometricType::a ? "A" : "C";
      if (p.type != PhotometricType::c) {
        // Type B and A grids are about another polar axis: only the spherical form describes them.
        if (o.form == "legendre" || o.form == "compact") {
          std::fprintf(stderr,
                       "haze fit: error: %s: a type %s profile is fitted in the spherical form only (--form "
                       "spherical or auto), got --form %s\n",
                       o.profile.c_str(), info.photometric_type.c_str(), o.form.c_str());
          return haze::cli::exit_failure;
        }
        spherical = true;
        info.asymmetry = -1;  // not defined about another polar axis (written as null)
      } else if (o.form == "auto" && profile.asymmetry > o.asymmetry_warning) {
        spherical = true;
        std::fprintf(stderr,
                     "haze fit: note: %s: the C=%g plane differs from the azimuthal average by %.1f%% of the peak at "
                     "gamma=%g, above --asymmetry-warning %.3g%%: fitting every C-plane (spherical form)\n",
                     o.profile.c_str(), profile.asymmetry_c_deg, 100 * profile.asymmetry, profile.asymmetry_gamma_deg,
                     100 * o.asymmetry_warning);
      } else if (o.form == "auto") {
        std::fprintf(stderr,
                     "haze fit: note: %s: asymmetry %.1f%% of the peak, within --asymmetry-warning %.3g%%: "
                     "symmetric form\n",
                     o.profile.c_str(), 100 * profile.asymmetry, 100 * o.asymmetry_warning);
      }
      if (!spherical && profile.asymmetry > o.asymmetry_warning)
        std::fprintf(stderr,
                     "haze fit: warning: %s is not rotationally symmetric: the C=%g plane differs from the "
                     "azimuthal average by %.1f%% of the peak at gamma=%g; the fit is of the average\n",
                     o.profile.c_str(), profile.asymmetry_c_deg, 100 * profile.asymmetry, profile.asymmetry_gamma_deg);
    }
  } catch (const ParseError& e) {
    std::fprintf(stderr, "haze fit: error: %s\n", e.report().c_str());
    return haze::cli::exit_failure;
  }
  double peak = 0;
  for (double v : profile.value) peak = std::max(peak, v);
  info.peak_candela = peak;
  if (!(peak > 0)) {
    std::fprintf(stderr, "haze fit: error: %s: the profile is zero everywhere\n", o.profile.c_str());
    return haze::cli::exit_failure;
  }
  if (spherical) return run_spherical(o, photometry, info);
  if (o.fit.order >= static_cast<int>(profile.theta_deg.size())) {
    std::fprintf(stderr, "haze fit: error: %s: --order %d needs more than the profile's %zu angles\n",
                 o.profile.c_str(), o.fit.order, profile.theta_deg.size());
    return haze::cli::exit_failure;
  }

  if (o.phase && o.form != "legendre") {
    std::fprintf(stderr, "haze fit: error: --form %s: phase functions are fitted in the legendre form only\n",
                 o.form.c_str());
    return haze::cli::exit_usage;
  }
  const auto t0 = std::chrono::steady_clock::now();
  FitResult fit, other;
  try {
    if (o.form == "compact") {
      fit = fit_compact(profile, o.fit, o.compact);
    } else {
      fit = fit_legendre(profile, o.fit);
      if (o.form == "auto") {
        // Both forms; the compact one wins when it needs fewer terms (and meets the tolerance
        // whenever the legendre one does).
        FitResult compact = fit_compact(profile, o.fit, o.compact);
        const bool better = compact.order < fit.order && (compact.met_tolerance || !fit.met_tolerance);
        other = better ? fit : compact;
        if (better) fit = compact;
        info.alternative = &other;
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "haze fit: error: %s: %s\n", o.profile.c_str(), e.what());
    return haze::cli::exit_failure;
  }
  info.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  try {
    write_file_atomically(o.output, distribution_json(fit, info));
    if (!o.plot.empty()) write_polar_plot(o.plot, profile, fit);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "haze fit: error: %s\n", e.what());
    return haze::cli::exit_failure;
  }
  if (o.phase && std::fabs(fit.data_integral - 1.0) > 0.01)
    std::fprintf(stderr,
                 "haze fit: warning: %s integrates to %.4g over the sphere (%s rule), not 1; the fit is "
                 "renormalised to 1 (a grid too coarse for the forward peak gives this)\n",
                 o.profile.c_str(), fit.data_integral, fit.weight_rule.c_str());
  if (fit.compact && fit.conversion_error > o.compact.max_conversion_error)
    std::fprintf(stderr,
                 "haze fit: warning: %s: the compact piece's series in the cosine loses %.1e of the peak to rounding "
                 "(the piece is too narrow for order %d); use --form legendre or auto\n",
                 o.profile.c_str(), fit.conversion_error, fit.order);
  if (!fit.met_tolerance && o.fit.order < 0)
    std::fprintf(stderr, "haze fit: warning: %s: tolerance %g not met up to order %d\n", o.profile.c_str(),
                 o.fit.tolerance, fit.order);
  // One line: the form written (and the other one's order with --form auto).
  std::string form, alternative;
  if (fit.compact) {
    char piece[96];
    std::snprintf(piece, sizeof piece, "compact on gamma %.4g-%.4g deg, ", std::acos(fit.piece_to) * 180 / std::numbers::pi,
                  std::acos(fit.piece_from) * 180 / std::numbers::pi);
    form = piece;
  }
  if (info.alternative)
    alternative = std::string(" (") + (other.compact ? "compact" : "legendre") + " needs order " +
                  std::to_string(other.order) + (other.met_tolerance ? "" : ", tolerance not met") + ")";
  std::printf("%s: %sorder %d%s, rms %.3g%%, max %.3g%% of peak, flux error %.1e, min/peak %.1e, %.3f s -> %s\n",
              o.profile.c_str(), form.c_str(), fit.order, alternative.c_str(), 100 * fit.rms_error, 100 * fit.max_error,
              fit.flux_error, fit.min_over_peak, info.seconds, o.output.c_str());
  return haze::cli::exit_ok;
}

haze::cli::Registration reg{
    "fit", "Fit a Legendre light distribution (or phase function) to a measured profile",
    [](CLI::App& sub) -> haze::cli::CommandBody {
      auto o = std::make_shared<Options>();
      sub.add_option("PROFILE", o->profile, "IES (.ies), EULUMDAT (.ldt) or CSV (.csv: angle deg, cd) profile; "
                                            "with --phase a CSV phase table (mu,p or theta_deg,p)")
          ->required();
      sub.add_option("-o,--output", o->output, "distribution file to write (JSON)")->required();
      sub.add_option("--tol", o->fit.tolerance, "largest relative RMS error to the peak")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--min-tol", o->fit.min_tolerance, "the fit's minimum must be >= -min-tol x peak")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      sub.add_option("--max-order", o->fit.max_order, "highest Legendre order tried")
          ->check(CLI::Range(0, haze::fit::max_distribution_order))->capture_default_str();
      sub.add_option("--order", o->fit.order, "force this Legendre order")->check(CLI::Range(0, haze::fit::max_distribution_order));
      sub.add_flag("--robust", o->fit.robust, "Huber loss on the residuals (noisy data)");
      sub.add_option("--robust-scale", o->fit.robust_scale, "Huber threshold, relative to the peak")
          ->check(CLI::PositiveNumber)->capture_default_str();
      sub.add_option("--plot", o->plot, "write a polar plot of data and fit (PNG)");
      sub.add_option("--tilt", o->tilt_deg,
                     "luminaire tilt in degrees from its photometered position, for the lamp factors of an IES "
                     "file's TILT=INCLUDE data (default 0)")
          ->check(CLI::Range(-180.0, 180.0));
      sub.add_option("--form", o->form,
                     "legendre: one series on the whole sphere; compact: one piece, zero beyond the angle where the "
                     "profile falls below --cutoff-fraction of the peak; spherical: every C-plane, spherical harmonics up to "
                     "degree 64; auto: spherical when the asymmetry exceeds --asymmetry-warning (and for type B/A "
                     "files), else legendre and compact, writing the one with fewer terms")
          ->check(CLI::IsMember({"legendre", "compact", "spherical", "auto"}))->capture_default_str();
      sub.add_option("--cutoff-fraction", o->compact.cutoff_fraction,
                     "compact form: the piece ends one node beyond the last value above this fraction of the peak")
          ->check(CLI::Range(0.0, 1.0))->capture_default_str();
      sub.add_flag("--phase", o->phase, "PROFILE is a tabulated phase function; writes a_n with a_0 = 1");
      sub.add_option("--asymmetry-warning", o->asymmetry_warning,
                     "warn when a C plane differs from the azimuthal average by more than this fraction of the peak; "
                     "with --form auto, fit every C-plane (spherical form) above it")
          ->check(CLI::NonNegativeNumber)->capture_default_str();
      return [o] { return run(*o); };
    }};

}  // namespace
