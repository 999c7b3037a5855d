#pragma once
// The one grammar of phase functions and light distributions, read from TOML scenes and JSON
// queries alike (through Value and Reader, with the same messages):
//   phase        = "isotropic" | "rayleigh" | "hazy-mie" | "murky-mie"
//                | {legendre = [a0, ...]}   Φ = (1/4π) Σ a_n P_n(μ)
//                | {power = [p0, ...]}      Φ = Σ p_n μ^n, in 1/sr, as written (scenes and queries;
//                                           isotropic is {power = [1/(4π)]}; see PowerCheck)
//                | {hg = g, order = N} | {hg = g, tol = t} | {hg = g} (t = 1e-4)
//                | {pieces = [{from = c0, to = c1, legendre = [...]} | {..., power = [...]}, ...]}
//                | {file = "phase.json"}    (`haze fit --phase` output)
//   distribution = "isotropic" | "light-ball" | {spot = n} (ς^n, n even)
//                | {spot = n, cutoff = c}   (ς^n on [c, 1], 0 below)
//                | {legendre = [b0, ...]}   D = Σ b_n P_n(ς) | {power = [p0, ...]} D = Σ p_n ς^n
//                | {pieces = [...]}         (as for a phase, legendre meaning Σ b_n P_n)
//                | {file = "profile.json"}  (`haze fit` output; its intensity is returned, and
//                                           needs_intensity set when it has none)
// Orders, exponents and coefficient counts are limited by input::max_order.
#include <functional>
#include <optional>
#include <string>

#include "haze/airlight/piecewise.hpp"
#include "haze/input/reader.hpp"
#include "haze/input/value.hpp"

namespace haze::input {

// What a description read as.
struct Function {
  airlight::PiecewiseCosine f;
  std::string name;          // for metadata: "rayleigh", "hg 0.5 order 8", "file d.json", ...
  double watt_per_sr = -1;   // a light distribution file's intensity; -1 otherwise
  bool needs_intensity = false;  // a light distribution file without "intensity" (-1 above)
};

// Reads a file named by {file = "..."}: returns its bytes and sets `shown` to the name to show
// in messages. Throws std::exception with a one-line reason. Null: files are refused.
using FileLoader = std::function<std::string(const std::string& name, std::string& shown)>;

// A phase {power = [...]} is the polynomial as written everywhere, Φ(μ) = Σ p_n μ^n in 1/sr.
// Scenes used to read it as (1/4π) Σ p_n μ^n; with PowerCheck::former_meaning a power phase
// whose coefficients integrate to 4π over the sphere (∫Φ dω = 4π within 1e-9: a normalised
// phase written for the former meaning) is refused with a note saying so. Pieces are checked
// when every piece is a power form. Queries never had the other meaning (PowerCheck::none).
enum class PowerCheck { none, former_meaning };

// Each reports its errors through `reader` and returns nullopt after any.
std::optional<Function> read_phase(Reader& reader, const Value& v, const std::string& path,
                                   const FileLoader& files, PowerCheck check = PowerCheck::none);
std::optional<Function> read_distribution(Reader& reader, const Value& v, const std::string& path,
                                          const FileLoader& files);

}  // namespace haze::input
