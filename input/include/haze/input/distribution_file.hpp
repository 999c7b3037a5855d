#pragma once
// Reading the file `haze fit` writes (its format: haze/fit/distribution_file.hpp): the one
// reader behind a scene's {file = "..."}, `haze fit`'s own read-back and the fuzzers.
#include <string>
#include <string_view>
#include <vector>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/piecewise.hpp"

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
// Throws std::invalid_argument for a compact (piecewise) file: use to_piecewise_cosine.
airlight::CosinePolynomial to_cosine_polynomial(const DistributionFile& d);
// Either form as an airlight PiecewiseCosine (one piece on [−1, 1] for the full-range form).
// Throws std::invalid_argument for pieces that overlap.
airlight::PiecewiseCosine to_piecewise_cosine(const DistributionFile& d);

}  // namespace haze::input
