#pragma once
// Measured light profiles: readers for IES LM-63, EULUMDAT and plain CSV, all producing one
// data model, a type C goniometric grid in candela.
//
// Angles (type C, the convention of both IES and EULUMDAT): γ ∈ [0°, 180°] is the angle from
// the luminaire's axis (γ = 0 straight down, the nadir, for a ceiling luminaire) and C ∈ [0°, 360°)
// the azimuth of the half-plane that contains the direction. haze's light axis is the γ = 0
// direction, so the distribution argument is ς = cos γ (docs/conventions.md §1).
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "haze/input/limits.hpp"

namespace haze::fit {

// How the file's C-planes were stored before they were unfolded to the full circle.
enum class Symmetry {
  rotational,    // one plane, the same in every azimuth
  quadrant,      // C 0–90, mirrored about the C0-C180 and C90-C270 planes
  bilateral_c0,  // C 0–180, mirrored about the C0-C180 plane (C → 360 − C)
  bilateral_c90, // C 90–270, mirrored about the C90-C270 plane (C → 180 − C)
  none,          // C 0–360 (a grid short of 360° wraps round to C = 0)
};

// The photometric type of the file's angles (IES LM-63 field "photometric type"; EULUMDAT and
// CSV are type C).
//  - C: planes C about the luminaire's axis (γ = 0, the nadir), the light frame itself.
//  - B (floodlights): lateral angle H and vertical angle V, the direction
//      sin H · x + cos H (cos V · z + sin V · y)
//    in the light frame, whose axis z is the photometric axis (H = V = 0), x (C = 0) the
//    direction H = +90° and y (C = 90°) the direction V = +90°. The grid is kept about the
//    polar axis x: plane angle C' = V (periodic; the planes behind the luminaire, |V| > 90°,
//    implied zero) and polar angle γ' = 90° − H.
//  - A: the direction sin V · y + cos V (cos H · z + sin H · x); polar axis y, C' = H,
//    γ' = 90° − V.
// A file of type B or A that starts its horizontal (vertical) angles at 0 is mirrored about
// H = 0 (V = 0).
enum class PhotometricType { c, b, a };

// Human-readable name of a Symmetry ("rotational", "quadrant", ...).
const char* symmetry_name(Symmetry s);

// A goniometric table in type C angles, with the symmetry already unfolded.
struct Photometry {
  // The file name as given to the reader (for messages and the output's "source").
  std::string source_file;
  // "IES LM-63-1986", "IES LM-63-1991", "IES LM-63-1995", "IES LM-63-2002", "IES LM-63-2019",
  // "EULUMDAT" or "CSV".
  std::string format;
  // The symmetry the file declared (or implied by its angle ranges).
  Symmetry symmetry = Symmetry::rotational;
  // Type C unless an IES file says otherwise. For types B and A, c_deg and gamma_deg below are
  // the native grid's C' and γ' (see PhotometricType), and plane_measured marks the planes
  // that were in the file (the others, behind the luminaire, are implied zeros).
  PhotometricType type = PhotometricType::c;
  std::vector<char> plane_measured;  // empty: every plane was in the file
  // C angles in degrees, strictly increasing in [0, 360), after unfolding the symmetry. One entry
  // (0) for a rotationally symmetric profile. The grid is periodic: the last plane is followed by
  // the first at C + 360°.
  std::vector<double> c_deg;
  // γ angles in degrees, strictly increasing, within [0, 180]. Directions outside
  // [gamma_deg.front(), gamma_deg.back()] were not measured; readers of IES and EULUMDAT files
  // state that the luminaire emits nothing there.
  std::vector<double> gamma_deg;
  // Luminous intensity in candela, intensity_cd[i][j] for C plane i and angle γ j, ≥ 0, with every
  // scale of the file applied (IES: candela multiplier and ballast factor; EULUMDAT: cd/klm times
  // the lamp flux in klm times the conversion factor).
  std::vector<std::vector<double>> intensity_cd;
  // Lamp flux declared by the file in lumen (all lamps), or −1 for absolute photometry / unknown.
  // Informational only: the fitter uses the flux of the table itself.
  double lamp_flux_lm = -1;
  // Luminaire flux the file declares in lumen (EULUMDAT: lamp flux times the light output
  // ratio), or −1 when it declares none. Informational only.
  double declared_luminaire_flux_lm = -1;
  // Notes a user should see (ignored TILT data, a converted field, ...), one sentence each.
  std::vector<std::string> notes;
  // Header keywords (IES: "[TEST]" → text, with [MORE] lines joined by '\n'; EULUMDAT: the
  // named text fields). Bytes are kept as in the file (not necessarily UTF-8).
  std::map<std::string, std::string> keywords;
};

// Reads an IES LM-63 file (1986, 1991, 1995, 2002 or 2019), photometric type C.
// `text` is the file's bytes; `file` its name for messages. With TILT=INCLUDE every candela value
// is multiplied by the file's factor at the luminaire tilt `tilt_deg` (degrees from the position
// it was photometered in, 0 = that position), interpolated linearly between the TILT angles; a
// tilt outside them is a ParseError at the nearest end's angle. Throws ParseError.
Photometry parse_ies(std::string_view text, const std::string& file, double tilt_deg = 0);
// Reads an EULUMDAT (.ldt) file, symmetry indicators 0–4, decimal points or commas.
// Throws ParseError.
Photometry parse_ldt(std::string_view text, const std::string& file);
// Reads a CSV of (angle from the axis in degrees, intensity in candela), one pair a line,
// separated by a comma, semicolon or blanks; '#' starts a comment; an optional header line.
// Angles strictly increasing, the first 0, the last ≤ 180 (no light is assumed beyond it).
// Throws ParseError.
Photometry parse_csv_profile(std::string_view text, const std::string& file);

// Reads `path` choosing the reader from its extension (.ies, .ldt, .csv, any case).
// Throws ParseError (also for an unreadable file or unknown extension, without a position).
// `tilt_deg` is parse_ies's (IES files only; EULUMDAT and CSV files carry no tilt factors).
Photometry read_profile(const std::string& path, double tilt_deg = 0);

// Largest input file the readers accept (profiles, phase tables, distribution files), in bytes:
// 64 MiB. Measured profiles stay below 1 MB; only synthetic grids near the formats' extremes
// (EULUMDAT's 3600 × 18001 values) would be larger, and those are refused.
inline constexpr std::uintmax_t max_input_file_bytes = input::max_file_bytes;

// The bytes of a regular file of at most max_input_file_bytes. Throws ParseError (no position) if it
// cannot be read, is not a regular file (a directory, a device, a pipe) or is larger.
std::string read_file_bytes(const std::string& path);

}  // namespace haze::fit
