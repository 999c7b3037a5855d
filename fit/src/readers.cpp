// Readers of measured light profiles: IES LM-63 (1986-2019), EULUMDAT and CSV.
//
// All three produce a Photometry: type C angles, candela, the symmetry unfolded to the full
// circle of C planes. What each format says, and what the readers accept:
//  - IES LM-63: a first line naming the version (none in 1986), header lines up to "TILT=",
//    then numbers read as one token stream, whatever the line breaks: lamps, lumens per lamp
//    (−1: absolute photometry), candela multiplier, vertical and horizontal angle counts,
//    photometric type, units, three dimensions; ballast factor, a factor that is the
//    ballast-lamp photometric factor up to 1995 and "future use" from 2002, input watts; the
//    angles; the candela values plane by plane. candela = value × multiplier × ballast factor
//    (× the ballast-lamp photometric factor for files older than LM-63-2002).
//  - EULUMDAT: one field per line (numbers may use a decimal comma); intensities in cd/klm,
//    scaled here by the lamps' total flux in klm and by the file's conversion factor.
//  - CSV: angle from the axis in degrees, intensity in candela.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"
#include "text_scanner.hpp"

namespace haze::fit {

using detail::TextScanner;
using detail::Token;
using detail::to_integer;
using detail::to_number;

const char* symmetry_name(Symmetry s) {
  switch (s) {
    case Symmetry::rotational: return "rotational";
    case Symmetry::quadrant: return "quadrant";
    case Symmetry::bilateral_c0: return "bilateral C0-C180";
    case Symmetry::bilateral_c90: return "bilateral C90-C270";
    case Symmetry::none: return "none";
  }
  return "?";
}

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Unfolds stored planes to the full circle [0, 360): mirror images per the symmetry, angles
// reduced mod 360, sorted, coincident planes (|ΔC| < 1e-9°) merged keeping the first.
void unfold(Photometry& p, Symmetry sym, const std::vector<double>& c_stored,
            const std::vector<std::vector<double>>& planes) {
  p.symmetry = sym;
  std::vector<std::pair<double, std::size_t>> all;
  auto add = [&](double c, std::size_t i) {
    c = std::fmod(c, 360.0);
    if (c < 0) c += 360.0;
    if (c > 360.0 - 1e-9) c = 0.0;
    all.emplace_back(c, i);
  };
  for (std::size_t i = 0; i < c_stored.size(); ++i) {
    const double c = c_stored[i];
    switch (sym) {
      case Symmetry::rotational: if (i == 0) add(0.0, 0); break;
      case Symmetry::quadrant: add(c, i); add(180 - c, i); add(180 + c, i); add(360 - c, i); break;
      case Symmetry::bilateral_c0: add(c, i); add(360 - c, i); break;
      case Symmetry::bilateral_c90: add(c, i); add(180 - c, i); break;
      case Symmetry::none: add(c, i); break;
    }
  }
  std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  p.c_deg.clear();
  p.intensity_cd.clear();
  for (const auto& [c, i] : all) {
    if (!p.c_deg.empty() && c - p.c_deg.back() < 1e-9) continue;
    p.c_deg.push_back(c);
    p.intensity_cd.push_back(planes[i]);
  }
}

// Mirrors a list of angles from 0 to 90 about 0 (−90 … 90), and the matching values.
void mirror_about_zero(std::vector<double>& angles, std::vector<std::size_t>& source) {
  source.clear();
  std::vector<double> out;
  if (angles.front() == 0) {
    for (std::size_t k = angles.size() - 1; k >= 1; --k) {
      out.push_back(-angles[k]);
      source.push_back(k);
    }
  }
  for (std::size_t k = 0; k < angles.size(); ++k) {
    out.push_back(angles[k]);
    source.push_back(k);
  }
  angles = out;
}

// A type B or A table (cd[H][V], both angle lists in [−90, 90]) as the native grid of
// profile.hpp: plane angle C' (V for B, H for A, taken mod 360), polar angle γ' = 90° − (H for
// B, V for A), the planes behind the luminaire (90° < C' < 270°) filled with zeros at the
// spacing of the last measured planes and marked unmeasured.
void convert_type_ab(Photometry& p, PhotometricType type, std::vector<double> h, std::vector<double> v,
                     const std::vector<std::vector<double>>& cd) {
  p.type = type;
  p.symmetry = Symmetry::none;
  std::vector<std::size_t> hs, vs;
  const bool mirror_h = h.front() == 0, mirror_v = v.front() == 0;
  mirror_about_zero(h, hs);
  mirror_about_zero(v, vs);
  if (mirror_h) p.notes.push_back("horizontal angles 0-90 mirrored about H = 0 (lateral symmetry)");
  if (mirror_v) p.notes.push_back("vertical angles 0-90 mirrored about V = 0");
  const bool b = type == PhotometricType::b;
  const std::vector<double>& plane = b ? v : h;  // C'
  const std::vector<double>& polar = b ? h : v;  // 90 − γ'
  // γ' ascending = polar angle descending.
  p.gamma_deg.clear();
  for (std::size_t k = polar.size(); k-- > 0;) p.gamma_deg.push_back(90.0 - polar[k]);
  std::vector<std::pair<double, std::vector<double>>> planes;
  for (std::size_t i = 0; i < plane.size(); ++i) {
    std::vector<double> values;
    for (std::size_t k = polar.size(); k-- > 0;) {
      const std::size_t hi = b ? hs[k] : hs[i], vi = b ? vs[i] : vs[k];
      values.push_back(cd[hi][vi]);
    }
    double c = plane[i] < 0 ? plane[i] + 360.0 : plane[i];
    if (c >= 360.0) c -= 360.0;
    planes.emplace_back(c, std::move(values));
  }
  std::sort(planes.begin(), planes.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  // The measured planes run 0..90 and 270..360 (the −90 plane at 270); behind, zeros.
  const double step = plane[plane.size() - 1] - plane[plane.size() - 2];
  p.c_deg.clear();
  p.intensity_cd.clear();
  p.plane_measured.clear();
  auto add = [&](double c, std::vector<double> values, char measured) {
    p.c_deg.push_back(c);
    p.intensity_cd.push_back(std::move(values));
    p.plane_measured.push_back(measured);
  };
  std::size_t k = 0;
  for (; k < planes.size() && planes[k].first <= 90.0; ++k) add(planes[k].first, planes[k].second, 1);
  const int fill = std::max(1, static_cast<int>(std::ceil(180.0 / step - 1e-9)));
  for (int f = 1; f < fill; ++f) add(90.0 + 180.0 * f / fill, std::vector<double>(polar.size(), 0.0), 0);
  for (; k < planes.size(); ++k) add(planes[k].first, planes[k].second, 1);
}

// Reads `count` strictly increasing angles in [lo, hi] from the token stream.
std::vector<double> read_angles(TextScanner& s, long count, const std::string& what, double lo, double hi,
                                std::vector<Token>* tokens, bool comma_separates, bool decimal_comma) {
  std::vector<double> out;
  for (long i = 0; i < count; ++i) {
    const Token t = s.next_token(comma_separates);
    const auto v = to_number(t.text, decimal_comma);
    if (!v) s.fail(t, what + " (degrees)");
    if (*v < lo || *v > hi) s.fail(t, what + " in [" + fmt(lo) + ", " + fmt(hi) + "]");
    if (!out.empty() && *v <= out.back()) s.fail(t, what + " greater than the previous one (" + fmt(out.back()) + ")");
    out.push_back(*v);
    if (tokens) tokens->push_back(t);
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// IES LM-63
// ---------------------------------------------------------------------------------------------
Photometry parse_ies(std::string_view text, const std::string& file, double tilt_deg) {
  TextScanner s(text, file);
  Photometry p;
  p.source_file = file;
  constexpr bool comma = true;  // commas separate numbers in the token stream

  // Version line.
  std::size_t line = 0;
  const std::string_view first = detail::trim(s.line(0));
  int version = 1986;
  // A version line starts "IESNA" or "IES:"; anything else is the 1986 form's free text.
  if (first.rfind("IESNA", 0) == 0 || first.rfind("IES:", 0) == 0) {
    if (first == "IESNA91") version = 1991;
    else if (first == "IESNA:LM-63-1995") version = 1995;
    else if (first == "IESNA:LM-63-2002") version = 2002;
    else if (first == "IES:LM-63-2019") version = 2019;
    else
      s.fail(Token{first, s.line_offset(0)},
             "IES version line IESNA91, IESNA:LM-63-1995, IESNA:LM-63-2002 or IES:LM-63-2019");
    line = 1;
  }
  p.format = "IES LM-63-" + std::to_string(version);

  // Header lines up to TILT=.
  std::string last_key;
  std::size_t tilt_line = s.line_count();
  for (; line < s.line_count(); ++line) {
    const std::string_view l = s.line(line);
    const std::string_view t = detail::trim(l);
    if (detail::lower(t.substr(0, 5)) == "tilt=") {
      tilt_line = line;
      break;
    }
    if (!t.empty() && t.front() == '[') {
      const std::size_t close = t.find(']');
      if (close != std::string_view::npos) {
        const std::string key(t.substr(0, close + 1));
        const std::string value(detail::trim(t.substr(close + 1)));
        if (key == "[MORE]" && !last_key.empty()) {
          p.keywords[last_key] += "\n" + value;
        } else {
          last_key = key;
          auto& slot = p.keywords[key];
          slot = slot.empty() ? value : slot + "\n" + value;
        }
        continue;
      }
    }
    // Free text (the 1986 form, or a stray line in a later one): kept with the previous keyword.
    if (!last_key.empty()) p.keywords[last_key] += "\n" + std::string(t);
    else p.keywords["[TEXT]"] += std::string(t) + "\n";
  }
  if (tilt_line == s.line_count()) s.fail(Token{{}, text.size()}, "a 'TILT=' line");

  const std::string_view tl = s.line(tilt_line);
  const std::size_t lead = tl.find_first_not_of(" \t");
  const std::string_view tilt = detail::trim(tl.substr(lead + 5));
  const std::string tilt_lower = detail::lower(tilt);
  s.seek(tilt_line + 1 < s.line_count() ? s.line_offset(tilt_line + 1) : text.size());
  double tilt_factor = 1.0;
  if (tilt_lower == "include") {
    // LM-63: <lamp-to-luminaire geometry> <# of pairs> <angles> <multiplying factors>. The
    // factors scale every candela value when the luminaire is tilted by that angle from the
    // position it was photometered in (lamps whose output depends on burning position); the tilt
    // is the user's (--tilt, default 0, the photometered position), interpolated linearly.
    const Token g = s.next_token(comma);
    const auto geometry = to_integer(g.text);
    if (!geometry || *geometry < 1 || *geometry > 3) s.fail(g, "TILT lamp-to-luminaire geometry 1, 2 or 3");
    const Token nt = s.next_token(comma);
    const auto n = to_integer(nt.text);
    if (!n || *n < 1) s.fail(nt, "number of TILT angles (integer >= 1)");
    std::vector<Token> atok;
    const std::vector<double> angles = read_angles(s, *n, "TILT angle", -180, 180, &atok, comma, false);
    std::vector<double> factors;
    for (long i = 0; i < *n; ++i) {
      const Token t = s.next_token(comma);
      const auto v = to_number(t.text);
      if (!v || *v < 0) s.fail(t, "TILT multiplying factor (number >= 0)");
      factors.push_back(*v);
    }
    if (tilt_deg < angles.front() || tilt_deg > angles.back())
      s.fail(tilt_deg < angles.front() ? atok.front() : atok.back(),
             "TILT angles that cover the luminaire tilt of " + fmt(tilt_deg) + " degrees (haze fit --tilt)");
    std::size_t k = 0;
    while (k + 1 < angles.size() && angles[k + 1] < tilt_deg) ++k;
    tilt_factor = k + 1 < angles.size()
                      ? factors[k] + (factors[k + 1] - factors[k]) * (tilt_deg - angles[k]) / (angles[k + 1] - angles[k])
                      : factors[k];
    p.notes.push_back("TILT=INCLUDE: candela values multiplied by " + fmt(tilt_factor) +
                      ", the lamp's factor at a luminaire tilt of " + fmt(tilt_deg) +
                      " degrees (lamp-to-luminaire geometry " + std::to_string(*geometry) + ")");
  } else if (tilt_lower != "none") {
    s.fail(Token{tilt, s.line_offset(tilt_line) + (tilt.data() - tl.data())},
           "TILT=NONE or TILT=INCLUDE (a separate TILT file is not supported; copy its data into the "
           "profile with TILT=INCLUDE)");
  }

  // Numeric block.
  auto positive_number = [&](const std::string& what) {
    const Token t = s.next_token(comma);
    const auto v = to_number(t.text);
    if (!v || *v <= 0) s.fail(t, what + " (number > 0)");
    return *v;
  };
  const Token lamps_t = s.next_token(comma);
  const auto lamps = to_integer(lamps_t.text);
  if (!lamps || *lamps < 1) s.fail(lamps_t, "number of lamps (integer >= 1)");
  const Token lumens_t = s.next_token(comma);
  const auto lumens = to_number(lumens_t.text);
  if (!lumens || (*lumens <= 0 && *lumens != -1)) s.fail(lumens_t, "lumens per lamp (number > 0, or -1)");
  const double multiplier = positive_number("candela multiplier");
  const Token nv_t = s.next_token(comma);
  const auto n_vertical = to_integer(nv_t.text);
  if (!n_vertical || *n_vertical < 2) s.fail(nv_t, "number of vertical angles (integer >= 2)");
  const Token nh_t = s.next_token(comma);
  const auto n_horizontal = to_integer(nh_t.text);
  if (!n_horizontal || *n_horizontal < 1) s.fail(nh_t, "number of horizontal angles (integer >= 1)");
  const Token type_t = s.next_token(comma);
  const auto type = to_integer(type_t.text);
  if (!type || *type < 1 || *type > 3) s.fail(type_t, "photometric type 1 (C), 2 (B) or 3 (A)");
  const bool type_c = *type == 1;
  const Token units_t = s.next_token(comma);
  const auto units = to_integer(units_t.text);
  if (!units || (*units != 1 && *units != 2)) s.fail(units_t, "units type 1 (feet) or 2 (meters)");
  for (const char* d : {"luminaire width", "luminaire length", "luminaire height"})
    detail::expect_number(s, d, comma);
  const double ballast = positive_number("ballast factor");
  const Token f2_t = s.next_token(comma);
  const auto factor2 = to_number(f2_t.text);
  if (!factor2 || *factor2 < 0)
    s.fail(f2_t, version < 2002 ? "ballast-lamp photometric factor (number > 0)" : "future-use field (number)");
  if (version < 2002 && *factor2 <= 0) s.fail(f2_t, "ballast-lamp photometric factor (number > 0)");
  detail::expect_number(s, "input watts", comma);

  std::vector<Token> vtok, htok;
  if (!type_c) {
    // Types B and A: both angle lists within [-90, 90], each from -90 or 0 (mirrored) to 90.
    const std::vector<double> v = read_angles(s, *n_vertical, "vertical angle", -90, 90, &vtok, comma, false);
    const std::vector<double> h = read_angles(s, *n_horizontal, "horizontal angle", -90, 90, &htok, comma, false);
    const char* tname = *type == 2 ? "B" : "A";
    if (v.front() != -90 && v.front() != 0)
      s.fail(vtok.front(), std::string("first vertical angle -90 or 0 (type ") + tname + ")");
    if (v.back() != 90) s.fail(vtok.back(), std::string("last vertical angle 90 (type ") + tname + ")");
    if (h.front() != -90 && h.front() != 0)
      s.fail(htok.front(), std::string("first horizontal angle -90 or 0 (type ") + tname + ")");
    if (h.back() != 90) s.fail(htok.back(), std::string("last horizontal angle 90 (type ") + tname + ")");
    if (h.size() < 2 || v.size() < 2)
      s.fail(h.size() < 2 ? htok.back() : vtok.back(), std::string("at least 2 horizontal and 2 vertical angles (type ") + tname + ")");
    const double scale = multiplier * ballast * (version < 2002 ? *factor2 : 1.0) * tilt_factor;
    std::vector<std::vector<double>> cd(h.size(), std::vector<double>(v.size()));  // [H][V]
    for (auto& row : cd)
      for (double& x : row) {
        const Token t = s.next_token(comma);
        const auto c = to_number(t.text);
        if (!c || *c < 0) s.fail(t, "candela value (number >= 0)");
        x = *c * scale;
      }
    const Token rest = s.next_token(comma);
    if (!rest.at_end()) s.fail(rest, "end of file after " + std::to_string(h.size() * v.size()) + " candela values");
    p.lamp_flux_lm = *lumens > 0 ? *lumens * static_cast<double>(*lamps) : -1;
    convert_type_ab(p, *type == 2 ? PhotometricType::b : PhotometricType::a, h, v, cd);
    return p;
  }
  p.gamma_deg = read_angles(s, *n_vertical, "vertical angle", 0, 180, &vtok, comma, false);
  const std::vector<double> h = read_angles(s, *n_horizontal, "horizontal angle", 0, 360, &htok, comma, false);
  if (p.gamma_deg.front() != 0 && p.gamma_deg.front() != 90)
    s.fail(vtok.front(), "first vertical angle 0 or 90 (type C)");
  if (p.gamma_deg.back() != 90 && p.gamma_deg.back() != 180)
    s.fail(vtok.back(), "last vertical angle 90 or 180 (type C)");
  Symmetry sym = Symmetry::none;
  if (h.size() == 1) {
    sym = Symmetry::rotational;
  } else if (h.front() == 0) {
    if (h.back() == 90) sym = Symmetry::quadrant;
    else if (h.back() == 180) sym = Symmetry::bilateral_c0;
    else if (h.back() > 180) sym = Symmetry::none;
    else s.fail(htok.back(), "last horizontal angle 90, 180 or above 180 (type C)");
  } else if (h.front() == 90) {
    if (h.back() != 270) s.fail(htok.back(), "last horizontal angle 270 when the first is 90 (type C)");
    sym = Symmetry::bilateral_c90;
  } else {
    s.fail(htok.front(), "first horizontal angle 0 or 90 (type C)");
  }

  const double scale = multiplier * ballast * (version < 2002 ? *factor2 : 1.0) * tilt_factor;
  std::vector<std::vector<double>> planes(h.size(), std::vector<double>(p.gamma_deg.size()));
  for (auto& plane : planes)
    for (double& v : plane) {
      const Token t = s.next_token(comma);
      const auto c = to_number(t.text);
      if (!c || *c < 0) s.fail(t, "candela value (number >= 0)");
      v = *c * scale;
    }
  const Token rest = s.next_token(comma);
  if (!rest.at_end()) s.fail(rest, "end of file after " + std::to_string(h.size() * p.gamma_deg.size()) + " candela values");

  p.lamp_flux_lm = *lumens > 0 ? *lumens * static_cast<double>(*lamps) : -1;
  unfold(p, sym, h, planes);
  return p;
}

// ---------------------------------------------------------------------------------------------
// EULUMDAT
// ---------------------------------------------------------------------------------------------
Photometry parse_ldt(std::string_view text, const std::string& file) {
  TextScanner s(text, file);
  Photometry p;
  p.source_file = file;
  p.format = "EULUMDAT";
  std::size_t line = 0;

  // One field per line for the header.
  auto field = [&](const std::string& what) -> Token {
    if (line >= s.line_count()) s.fail(Token{{}, text.size()}, what);
    const std::string_view l = s.line(line);
    const std::string_view t = detail::trim(l);
    const std::size_t off = s.line_offset(line) + static_cast<std::size_t>(t.data() - l.data());
    ++line;
    return Token{t, off};
  };
  auto text_field = [&](const std::string& key) { p.keywords[key] = std::string(field(key).text); };
  auto number_field = [&](const std::string& what) {
    const Token t = field(what + " (number)");
    const auto v = to_number(t.text, true);
    if (!v) s.fail(t, what + " (number)");
    return std::pair{*v, t};
  };
  auto integer_field = [&](const std::string& what, long lo, long hi) {
    const std::string full = what + " (integer " + std::to_string(lo) + " to " + std::to_string(hi) + ")";
    const Token t = field(full);
    const auto v = to_integer(t.text, true);
    if (!v || *v < lo || *v > hi) s.fail(t, full);
    return std::pair{*v, t};
  };

  text_field("company");
  integer_field("type indicator Ityp", 0, 3);
  // Plain variables, not structured bindings: the lambdas below capture them (C++20 allows
  // capturing bindings, clang before 16 does not, and the fuzzing build uses clang 14).
  const auto isym_field = integer_field("symmetry indicator Isym", 0, 4);
  const long isym = isym_field.first;
  const Token isym_t = isym_field.second;
  const auto mc_field = integer_field("number of C planes Mc", 1, 3600);
  const long mc = mc_field.first;
  const Token mc_t = mc_field.second;
  number_field("distance between C planes Dc");
  const auto [ng, ng_t] = integer_field("number of gamma angles Ng", 2, 18001);
  number_field("distance between gamma angles Dg");
  for (const char* k : {"measurement report", "luminaire name", "luminaire number", "file name", "date/user"})
    text_field(k);
  for (const char* k : {"luminaire length", "luminaire width", "luminaire height", "luminous area length",
                        "luminous area width", "luminous area height C0", "luminous area height C90",
                        "luminous area height C180", "luminous area height C270", "downward flux fraction"})
    number_field(k);
  const double lor = number_field("light output ratio LORL (%)").first;
  const auto [conversion, conv_t] = number_field("conversion factor for luminous intensities");
  if (conversion <= 0) s.fail(conv_t, "conversion factor for luminous intensities (number > 0)");
  number_field("tilt of the luminaire during measurement");
  const auto [sets, sets_t] = integer_field("number of standard sets of lamps", 1, 20);
  double flux = 0;
  for (long i = 0; i < sets; ++i) {
    const Token nl = field("number of lamps (integer)");
    if (!to_integer(nl.text, true)) s.fail(nl, "number of lamps (integer)");
    text_field("lamp type");
    const auto [f, f_t] = number_field("total luminous flux of lamps (lm)");
    if (f == 0) s.fail(f_t, "total luminous flux of lamps (lm, nonzero)");
    flux += std::fabs(f);
    text_field("colour temperature");
    text_field("colour rendering");
    number_field("wattage including ballast");
  }

  // Numeric blocks: a token stream from here (one value a line in practice).
  s.seek(line < s.line_count() ? s.line_offset(line) : text.size());
  constexpr bool comma = false;  // commas are decimal points in EULUMDAT
  for (int k = 0; k < 10; ++k) detail::expect_number(s, "direct ratio", comma, true);
  std::vector<Token> ctok, gtok;
  const std::vector<double> c = read_angles(s, mc, "C angle", 0, 360, &ctok, comma, true);
  p.gamma_deg = read_angles(s, ng, "gamma angle", 0, 180, &gtok, comma, true);

  // Stored planes per symmetry: indices first, first + 1, ... (count of them, mod Mc) into the
  // list of all Mc C angles. The EULUMDAT definition numbers them Mc1..Mc2 (1-based): Isym 0:
  // 1..Mc; 1: 1..1; 2: 1..Mc/2+1 (C0 to C180); 3: 3Mc/4+1..3Mc/4+1+Mc/2, i.e. from C270 through
  // C0 to C90, the indices past Mc wrapping round; 4: 1..Mc/4+1 (C0 to C90).
  std::size_t first = 0, count = static_cast<std::size_t>(mc);
  Symmetry sym = Symmetry::none;
  auto need_divisible = [&](long d) {
    if (mc % d != 0) s.fail(mc_t, "number of C planes Mc divisible by " + std::to_string(d) + " for Isym " + std::to_string(isym));
  };
  auto need_angle = [&](std::size_t i, double a) {
    if (std::fabs(c[i] - a) > 1e-6)
      s.fail(ctok[i], "C angle " + fmt(a) + " (Isym " + std::to_string(isym) + " stores C planes from " +
                          (isym == 3 ? "C270 through C0 to C90" : isym == 4 ? "C0 to C90" : "C0 to C180") + ")");
  };
  switch (isym) {
    case 0: sym = Symmetry::none; break;
    case 1: sym = Symmetry::rotational; count = 1; break;
    case 2: need_divisible(2); sym = Symmetry::bilateral_c0; count = mc / 2 + 1; need_angle(0, 0); need_angle(mc / 2, 180); break;
    case 3: need_divisible(4); sym = Symmetry::bilateral_c90; first = 3 * mc / 4; count = mc / 2 + 1; need_angle(0, 0); need_angle(first, 270); need_angle(mc / 4, 90); break;
    case 4: need_divisible(4); sym = Symmetry::quadrant; count = mc / 4 + 1; need_angle(0, 0); need_angle(mc / 4, 90); break;
  }
  (void)isym_t;
  (void)ng_t;
  (void)sets_t;
  const double scale = conversion * flux / 1000.0;
  std::vector<double> c_stored;
  std::vector<std::vector<double>> planes;
  for (std::size_t i = 0; i < count; ++i) {
    c_stored.push_back(isym == 1 ? 0.0 : c[(first + i) % static_cast<std::size_t>(mc)]);
    std::vector<double> plane(p.gamma_deg.size());
    for (double& v : plane) {
      const Token t = s.next_token(comma);
      const auto x = to_number(t.text, true);
      if (!x || *x < 0) s.fail(t, "luminous intensity in cd/klm (number >= 0)");
      v = *x * scale;
    }
    planes.push_back(std::move(plane));
  }
  const Token rest = s.next_token(comma);
  if (!rest.at_end())
    s.fail(rest, "end of file after " + std::to_string(count * p.gamma_deg.size()) + " luminous intensities");
  if (conversion != 1.0) p.notes.push_back("intensities multiplied by the file's conversion factor " + fmt(conversion));
  p.lamp_flux_lm = flux;
  p.declared_luminaire_flux_lm = lor > 0 ? flux * lor / 100.0 : -1;
  unfold(p, sym, c_stored, planes);
  return p;
}

// ---------------------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------------------
Photometry parse_csv_profile(std::string_view text, const std::string& file) {
  TextScanner s(text, file);
  Photometry p;
  p.source_file = file;
  p.format = "CSV";
  std::vector<double> values;
  for (const auto& f : detail::read_two_column_table(s, "2 fields (angle in degrees, intensity in cd)").rows) {
    const auto a = to_number(f[0].text);
    if (!a) s.fail(f[0], "angle from the axis in degrees");
    if (p.gamma_deg.empty() && *a != 0) s.fail(f[0], "first angle 0 (the axis)");
    if (*a < 0 || *a > 180) s.fail(f[0], "angle in [0, 180] degrees");
    if (!p.gamma_deg.empty() && *a <= p.gamma_deg.back())
      s.fail(f[0], "angle greater than the previous one (" + fmt(p.gamma_deg.back()) + ")");
    const auto v = to_number(f[1].text);
    if (!v || *v < 0) s.fail(f[1], "intensity in cd (number >= 0)");
    p.gamma_deg.push_back(*a);
    values.push_back(*v);
  }
  if (p.gamma_deg.size() < 2) s.fail(Token{{}, text.size()}, "at least 2 rows (angle, intensity)");
  unfold(p, Symmetry::rotational, {0.0}, {values});
  return p;
}

std::string read_file_bytes(const std::string& path) {
  // Size first, so that a huge file or a device (/dev/zero) is an error, not an endless read.
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status))
    throw ParseError(path, 0, 0, "expected a regular file got '" + quote_for_message(path) + "'");
  if (!ec && std::filesystem::is_regular_file(status)) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (!ec && size > max_input_file_bytes)
      throw ParseError(path, 0, 0, "expected a file of at most " + std::to_string(max_input_file_bytes) +
                                       " bytes (64 MiB) got " + std::to_string(size) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParseError(path, 0, 0, "expected a readable file got '" + quote_for_message(path) + "'");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

Photometry read_profile(const std::string& path, double tilt_deg) {
  const std::size_t dot = path.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : detail::lower(path.substr(dot));
  if (ext != ".ies" && ext != ".ldt" && ext != ".csv")
    throw ParseError(path, 0, 0, "expected a file name ending in .ies, .ldt or .csv got '" + quote_for_message(path) + "'");
  const std::string bytes = read_file_bytes(path);
  if (ext == ".ies") return parse_ies(bytes, path, tilt_deg);
  if (ext == ".ldt") return parse_ldt(bytes, path);
  return parse_csv_profile(bytes, path);
}

}  // namespace haze::fit
