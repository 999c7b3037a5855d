#pragma once
// Reading the file `haze fit` writes (its format: haze/fit/distribution_file.hpp): the one
// reader behind a scene's {file = "..."}, `haze fit`'s own read-back and the fuzzers.
#include <string>
#include <string_view>
#include <vector>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/airlight/spherical.hpp"

namespace haze::input {

// A distribution file read back: its Legendre coefficients (b_n or a_n) and the intensity
// scale in W/sr (light; 1/(4π) for a phase function).
struct DistributionFile {
  bool phase = false;
  // Full-range form: the coefficients. Compact form: empty, and `pieces` holds the pieces.
  std::vector<double> legendre;
  struct Piece {
    double from = -1, to = 1;
    std::vector<double> legendre;
  };
  std::vector<Piece> pieces;
  // Spherical form ("form": "spherical"): the real spherical-harmonic coefficients a_{l,m} in
  // airlight::SphericalHarmonics' order ((degree + 1)² values, a_00 = 1), `legendre` and `pieces`
  // empty; spherical_degree = −1 for the other forms.
  int spherical_degree = -1;
  std::vector<double> spherical;
  double watt_per_sr = 0;  // −1 for a light file without "intensity" (the scene must give it)
  double candela = 0;
};

// Which "kind" a reader accepts.
enum class DistributionKind { any, light, phase };

// The file from its bytes; `file` names it in messages. The order (coefficients − 1) is at
// most input::max_order. Throws ParseError for a file that is not valid JSON (line and
// column of the JSON error), lacks the fields or is not of the kind `expect` (no position: line 0).
DistributionFile parse_distribution_file(std::string_view bytes, const std::string& file,
                                         DistributionKind expect = DistributionKind::any);

// The file's function as an airlight CosinePolynomial: D(ς) = Σ b_n P_n for a light (scale by
// watt_per_sr for the intensity), Φ(μ) with its 1/(4π) included (c_n = a_n/(4π)) for a phase
// function.
// Throws std::invalid_argument for a compact (piecewise) or spherical file: use
// to_piecewise_cosine or to_spherical_harmonics.
airlight::CosinePolynomial to_cosine_polynomial(const DistributionFile& d);
// Either form as an airlight PiecewiseCosine (one piece on [−1, 1] for the full-range form).
// Throws std::invalid_argument for pieces that overlap, or for a spherical file.
airlight::PiecewiseCosine to_piecewise_cosine(const DistributionFile& d);
// A light file as a spherical-harmonic distribution in the light frame (axis + C = 0 plane):
// the spherical form as it is, the legendre form as its zonal expansion (a_{l,0} = b_l). Throws
// std::invalid_argument for a compact file or a phase function.
airlight::SphericalHarmonics to_spherical_harmonics(const DistributionFile& d);

// Highest degree of a spherical file.
inline constexpr int max_spherical_degree = 64;

}  // namespace haze::input
