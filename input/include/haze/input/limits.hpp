#pragma once
#include <cstdint>
// Limits of what an input (scene, query, distribution file) may ask for.

namespace haze::input {

// Highest polynomial order (coefficients − 1) of a phase function or light distribution: of a
// series in a scene or a query, of a spot exponent or a truncated Henyey-Greenstein phase, and
// of a distribution file (the highest `haze fit` writes).
inline constexpr int max_order = 1024;

// Largest input file read, in bytes (64 MiB): a scene, a distribution file, a measured profile.
inline constexpr std::uintmax_t max_file_bytes = std::uintmax_t{64} << 20;

}  // namespace haze::input
