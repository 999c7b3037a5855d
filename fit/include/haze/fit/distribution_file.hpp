#pragma once
// The file `haze fit` writes: a Legendre light distribution or phase function, in JSON, that a
// scene's light (or medium) can name.
//
// Light ("kind": "light_distribution"), in one of two forms ("form"):
//   "legendre": D(ς) = Σ_n b_n P_n(ς) ("legendre_b"), ς = cosine from the light's axis (type C:
//   γ = 0, the nadir of a ceiling luminaire), b_0 = 1;
//   "compact": "pieces": [{"from": ς_c, "to": ς_u, "legendre": [c_0, ...]}], D(ς) = Σ c_n P_n(ς)
//   on [from, to] and 0 elsewhere (the schema of haze airlight's {"pieces": [...]}), with the
//   same polynomial in the piece's variable t = (2ς − from − to)/(to − from) under
//   "pieces_mapped" (better conditioned; informational); the mean of D over the sphere is 1.
//   In both forms the light's radiant intensity is I·D(ς) with I given as
//   "intensity": {"candela": I_v, "watt_per_sr": I_v / K, "luminous_efficacy_lm_per_w": K}
//   and K = 683 lm/W (the efficacy at 555 nm, the definition of the candela; a white source has
//   a lower efficacy, so watt_per_sr is the radiant intensity of a 555 nm source that looks as
//   bright). The flux is 4π·I·b_0.
//   "spherical" (asymmetric profiles, all C-planes): "degree": N and "spherical_a": the (N+1)²
//   real spherical-harmonic coefficients a_{l,m} of D(ω) = Σ a_{l,m} Y_l^m(γ, C) in the order
//   a_00, a_1−1, a_10, a_11, a_2−2, ... (index l² + l + m), a_00 = 1, with
//   Y_l^m = S_l^|m|(cos γ)·cos(mC) for m ≥ 0 and S_l^|m|(cos γ)·sin(|m|C) for m < 0, S the
//   Schmidt semi-normalised associated Legendre functions (S_l^0 = P_l; airlight/spherical.hpp).
//   γ and C are type C angles in the light's frame: γ from the light's axis, C from its C = 0
//   direction ("c0" of a scene light), C = 90° at c0 × axis (counter-clockwise seen from behind
//   the light). Type B and A files are converted to this frame (fit/profile.hpp); the file
//   records "photometric_type". Intensity as in the other forms; flux 4π·I.
// Phase ("kind": "phase_function"): Φ(μ) = (1/4π) Σ_n a_n P_n(μ), a_0 = 1 (paper eq. 11).
//
// Both record the source file and format, the order, and the fit's errors (relative to the
// peak): rms_error, max_error, rms_error_sphere, flux_error, min_over_peak, and the tolerance
// asked for.
#include <string>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/fit/fit.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/spherical_fit.hpp"
#include "haze/input/distribution_file.hpp"
#include "haze/input/limits.hpp"

namespace haze::fit {

// Luminous efficacy used to turn candela into W/sr (lm/W).
inline constexpr double luminous_efficacy_lm_per_w = 683.0;

// What the file says besides the fit itself.
struct DistributionInfo {
  std::string source_file;   // as given on the command line
  std::string source_format; // Photometry::format, or "CSV phase table"
  bool phase = false;        // phase function (true) or light distribution
  double asymmetry = 0;      // SymmetricProfile::asymmetry (light only); < 0: not defined (type B/A, written as null)
  double peak_candela = 0;   // light: the profile's peak (cd)
  FitOptions options;
  double seconds = 0;        // run time of the fit
  // The other form's fit when both were made (haze fit --form auto), recorded under
  // "alternative" for the comparison of term counts; null otherwise.
  const FitResult* alternative = nullptr;
  // "C", "B" or "A": the file's photometric type (spherical form).
  std::string photometric_type = "C";
};

// The JSON text of the file (pretty-printed, ending in '\n').
std::string distribution_json(const FitResult& fit, const DistributionInfo& info);
// The same for the spherical form (info.alternative, when set, is the symmetric fit of the
// azimuthal average that --form auto did not choose).
std::string distribution_json(const SphericalFitResult& fit, const DistributionInfo& info);

// Writes `text` to `path` through a temporary file in the same directory and a rename, so that
// a reader never sees a half-written file. Throws std::runtime_error with the path and the
// system's reason on failure.
void write_file_atomically(const std::string& path, const std::string& text);

// A distribution file read back (input::DistributionFile, read by the one reader in haze::input
// that scenes use too): its Legendre coefficients (b_n or a_n) and the intensity scale in W/sr
// (light; 1/(4π) for a phase function). Throws ParseError for a file that is not valid JSON or
// lacks the fields (line and column of the JSON error; no position for a missing field).
using input::DistributionFile;
DistributionFile read_distribution_file(const std::string& path);
// The same from the file's bytes (input::parse_distribution_file); `file` names it in messages.
// The order (coefficients − 1) is at most max_distribution_order.
using input::parse_distribution_file;

// Highest Legendre order of a distribution file, the highest `haze fit` writes and the highest
// a scene or `haze airlight` accepts.
inline constexpr int max_distribution_order = input::max_order;

// The file's function as an airlight CosinePolynomial (input::to_cosine_polynomial) or
// PiecewiseCosine (input::to_piecewise_cosine).
using input::to_cosine_polynomial;
using input::to_piecewise_cosine;

}  // namespace haze::fit
