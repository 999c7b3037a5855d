#include "haze/input/grammar.hpp"

#include <cmath>
#include <numbers>
#include <span>
#include <stdexcept>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/input/distribution_file.hpp"
#include "haze/input/limits.hpp"
#include "haze/input/parse_error.hpp"

namespace haze::input {

namespace {

namespace al = haze::airlight;

// "in [0, 1024]": the orders and exponents an input may give.
std::string order_range() { return "in [0, " + std::to_string(max_order) + "]"; }

// A file written by `haze fit` of one kind, read by parse_distribution_file.
std::optional<DistributionFile> fit_file(Reader& reader, const Value& v, const std::string& path, bool phase,
                                         const FileLoader& files) {
  if (!v.is_string()) {
    reader.fail(v, path, "a file name (a string)");
    return std::nullopt;
  }
  const char* kind = phase ? "phase_function" : "light_distribution";
  const char* key = phase ? "legendre_a" : "legendre_b";
  std::string shown = v.string(), text;
  try {
    if (!files) throw std::runtime_error("files are not read here");
    text = files(v.string(), shown);
  } catch (const std::exception& e) {
    reader.error(v.position(), path + ": " + e.what() + "; expected a file written by haze fit (\"kind\": \"" + kind +
                                   "\" with a \"" + key + "\" array)");
    return std::nullopt;
  }
  try {
    DistributionFile d = parse_distribution_file(text, shown, phase ? DistributionKind::phase : DistributionKind::light);
    if (d.spherical_degree >= 0) {
      // Written by haze fit --form spherical (or auto on an asymmetric profile); the render path
      // does not take asymmetric distributions yet.
      reader.error(v.position(), path + ": \"" + shown +
                                     "\" is a spherical (asymmetric) distribution, which scenes do not support yet; "
                                     "expected a legendre or compact file (haze fit --form legendre, compact or auto "
                                     "--asymmetry-warning 1)");
      return std::nullopt;
    }
    return d;
  } catch (const ParseError& e) {
    const bool at = e.line() > 0;  // none for a missing or malformed field
    reader.error(v.position(), path + ": cannot read \"" + shown + "\"" +
                                   (at ? " at line " + std::to_string(e.line()) + ", column " + std::to_string(e.column())
                                       : "") +
                                   ": " + e.message());
    return std::nullopt;
  }
}

// {legendre = [...]} or {power = [...]} of a phase (legendre: (1/4π) Σ a_n P_n; power: Σ p_n μ^n
// as written) or a light.
al::CosinePolynomial series(bool legendre, std::vector<double> c, bool phase) {
  if (legendre) return phase ? al::phase::legendre(c) : al::distribution::legendre(c);
  return al::CosinePolynomial::from_power(c);
}

// ∫ Σ p_n μ^n dμ over [c0, c1], from the coefficients (no quadrature).
double power_integral(const std::vector<double>& p, double c0, double c1) {
  double sum = 0, a = c0, b = c1;  // a = c0^(n+1), b = c1^(n+1)
  for (std::size_t n = 0; n < p.size(); ++n, a *= c0, b *= c1) sum += p[n] * (b - a) / static_cast<double>(n + 1);
  return sum;
}

// True when 2π ∫ Φ dμ is 4π within 1e-9: coefficients of the former scene meaning.
bool former_power_meaning(double integral_dmu) {
  const double solid = 2 * std::numbers::pi * integral_dmu, four_pi = 4 * std::numbers::pi;
  return std::abs(solid - four_pi) <= 1e-9 * four_pi;
}

std::string former_power_note(const Reader& reader) {
  return reader.spell(": ∫Φ dω = 4π, the coefficients of the former scene meaning Φ = (1/4π) Σ p_n μ^n; "
                      "{power = [...]} is now the polynomial as written, Φ(μ) = Σ p_n μ^n in 1/sr (as in haze "
                      "airlight): expected coefficients with ∫Φ dω = 1 (divide each by 4π) or {legendre = [...]}");
}

// [{from = c0, to = c1, legendre = [...]} | {..., power = [...]}, ...]
std::optional<al::PiecewiseCosine> pieces(Reader& reader, const Value& v, const std::string& path, bool phase,
                                          PowerCheck check) {
  const std::string piece = reader.spell("{from = c0, to = c1, legendre = [...]} or {from = c0, to = c1, power = [...]}");
  if (!v.is_array() || v.size() == 0) {
    reader.fail(v, path, "a non-empty array of pieces " + piece);
    return std::nullopt;
  }
  static constexpr std::string_view keys[] = {"from", "to", "legendre", "power"};
  std::vector<al::CosinePiece> out;
  bool ok = true, all_power = true;
  double power_dmu = 0;  // ∫ Φ dμ of the power pieces
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Value p = v.at(i);
    const std::string pi = path + "[" + std::to_string(i) + "]";
    if (!p.is_table()) {
      reader.fail(p, pi, "a piece " + piece);
      ok = false;
      continue;
    }
    TableReader r(reader, p, pi);
    const auto from = r.take("from"), to = r.take("to"), leg = r.take("legendre"), pow = r.take("power");
    std::optional<double> c0, c1;
    std::optional<std::vector<double>> c;
    if (!from || !to) {
      reader.error(p.position(), pi + ": expected a piece " + piece + ", without " + (from ? "to" : "from"));
    } else if (leg.has_value() == pow.has_value()) {
      reader.error(p.position(), pi + ": expected exactly one of legendre or power, got " +
                                     std::to_string(leg.has_value() + pow.has_value()));
    } else {
      c0 = reader.number(*from, r.key_path("from"), -1, 1, false, "in [-1, 1]");
      c1 = reader.number(*to, r.key_path("to"), -1, 1, false, "in [-1, 1]");
      c = reader.coefficients(leg ? *leg : *pow, r.key_path(leg ? "legendre" : "power"));
    }
    r.finish(keys, "a piece");
    if (!c0 || !c1 || !c) {
      ok = false;
      continue;
    }
    if (leg) all_power = false;
    else power_dmu += power_integral(*c, std::min(*c0, *c1), std::max(*c0, *c1));
    out.push_back({*c0, *c1, series(leg.has_value(), std::move(*c), phase)});
  }
  if (!ok) return std::nullopt;
  if (phase && check == PowerCheck::former_meaning && all_power && former_power_meaning(power_dmu)) {
    reader.error(v.position(), path + former_power_note(reader));
    return std::nullopt;
  }
  return al::PiecewiseCosine::from_pieces(std::move(out));
}

// A function by name.
struct Named {
  const char* name;
  al::PiecewiseCosine (*make)();
};

// The part of a phase or distribution that is not a table: one of `names`, or an error (an
// unknown name, or a value neither a string nor a table). True when `v` was handled so.
bool by_name(Reader& reader, const Value& v, const std::string& path, const char* what,
             std::span<const Named> names, const std::string& expected, std::optional<Function>& out) {
  if (v.is_string()) {
    const std::string name = v.string();
    for (const Named& n : names)
      if (name == n.name) {
        out = Function{n.make(), name};
        return true;
      }
    reader.error(v.position(), path + ": unknown " + what + " \"" + name + "\"; expected " + expected);
    return true;
  }
  if (!v.is_table()) {
    reader.fail(v, path, expected);
    return true;
  }
  return false;
}

std::optional<Function> phase(Reader& reader, const Value& v, const std::string& path, const FileLoader& files,
                              PowerCheck check) {
  static constexpr std::string_view table_keys[] = {"legendre", "power", "hg", "order", "tol", "pieces", "file"};
  const std::string expected = reader.spell(
      "\"isotropic\", \"rayleigh\", \"hazy-mie\", \"murky-mie\", {legendre = [...]}, "
      "{power = [...]}, {hg = g, order = N}, {hg = g, tol = t}, {pieces = [...]} or {file = \"fit.json\"}");
  static constexpr Named names[] = {{"isotropic", [] { return al::PiecewiseCosine(al::phase::isotropic()); }},
                                    {"rayleigh", [] { return al::PiecewiseCosine(al::phase::rayleigh()); }},
                                    {"hazy-mie", [] { return al::PiecewiseCosine(al::phase::hazy_mie()); }},
                                    {"murky-mie", [] { return al::PiecewiseCosine(al::phase::murky_mie()); }}};
  std::optional<Function> out;
  if (by_name(reader, v, path, "phase function", names, expected, out)) return out;
  TableReader r(reader, v, path);
  const auto leg = r.take("legendre"), pow = r.take("power"), hg = r.take("hg"), pcs = r.take("pieces"),
             file = r.take("file");
  const int forms = leg.has_value() + pow.has_value() + hg.has_value() + pcs.has_value() + file.has_value();
  if (forms != 1) {
    reader.error(v.position(), path + ": expected exactly one of legendre, power, hg, pieces or file, got " +
                                   std::to_string(forms));
    r.finish(table_keys, {}, "", "a phase table");
    return std::nullopt;
  }
  const char* used_key = leg ? "legendre" : pow ? "power" : hg ? "hg" : pcs ? "pieces" : "file";
  if (file) {
    if (auto f = fit_file(reader, *file, r.key_path("file"), true, files))
      out = Function{to_piecewise_cosine(*f), "file " + file->string()};
  } else if (leg || pow) {
    if (auto c = reader.coefficients(leg ? *leg : *pow, r.key_path(used_key))) {
      const std::size_t order = c->size() - 1;
      if (pow && check == PowerCheck::former_meaning && former_power_meaning(power_integral(*c, -1, 1)))
        reader.error(pow->position(), r.key_path("power") + former_power_note(reader));
      else
        out = Function{series(leg.has_value(), std::move(*c), true),
                       std::string(used_key) + " order " + std::to_string(order)};
    }
  } else if (pcs) {
    if (auto f = pieces(reader, *pcs, r.key_path("pieces"), true, check))
      out = Function{std::move(*f), "pieces " + std::to_string(pcs->size())};
  } else {
    const auto g = reader.number(*hg, r.key_path("hg"), -0.999, 0.999, false, "in [-0.999, 0.999]");
    const auto order = r.take("order"), tol = r.take("tol");
    if (order && tol) {
      reader.error(tol->position(), path + ": expected either order or tol with hg, not both");
    } else if (order) {
      const auto o = reader.integer(*order, r.key_path("order"), 0, max_order, order_range());
      if (g && o)
        out = Function{al::phase::henyey_greenstein(*g, static_cast<int>(*o)),
                       "hg " + Reader::format(*g) + " order " + std::to_string(*o)};
    } else {
      std::optional<double> t = 1e-4;
      if (tol) t = reader.number(*tol, r.key_path("tol"), 0, 1, true, "in (0, 1]");
      if (g && t)
        out = Function{al::phase::henyey_greenstein_tol(*g, *t, max_order),
                       "hg " + Reader::format(*g) + " tol " + Reader::format(*t)};
    }
    static constexpr std::string_view used[] = {"hg", "order", "tol"};
    r.finish(used, table_keys, "with hg", "a phase table");
    return out;
  }
  const std::string_view used[] = {used_key};
  r.finish(used, table_keys, "with " + std::string(used_key), "a phase table");
  return out;
}

std::optional<Function> distribution(Reader& reader, const Value& v, const std::string& path,
                                     const FileLoader& files) {
  static constexpr std::string_view table_keys[] = {"spot", "cutoff", "legendre", "power", "pieces", "file"};
  const std::string expected = reader.spell(
      "\"isotropic\", \"light-ball\", {spot = n}, {spot = n, cutoff = c}, {legendre = [...]}, {power = [...]}, "
      "{pieces = [...]} or {file = \"name.json\"}");
  static constexpr Named names[] = {
      {"isotropic", [] { return al::PiecewiseCosine(al::distribution::isotropic()); }},
      {"light-ball", [] { return al::PiecewiseCosine(al::distribution::light_ball()); }}};
  std::optional<Function> out;
  if (by_name(reader, v, path, "distribution", names, expected, out)) return out;
  TableReader r(reader, v, path);
  const auto spot = r.take("spot"), leg = r.take("legendre"), pow = r.take("power"), pcs = r.take("pieces"),
             file = r.take("file"), cutoff = r.take("cutoff");
  const int forms = spot.has_value() + leg.has_value() + pow.has_value() + pcs.has_value() + file.has_value();
  if (cutoff && !spot) {
    reader.error(cutoff->position(), r.key_path("cutoff") + ": " + reader.spell("a cutoff needs spot = n in the same table"));
  } else if (forms != 1) {
    reader.error(v.position(), path + ": expected exactly one of spot, legendre, power, pieces or file, got " +
                                   std::to_string(forms));
  } else if (spot && cutoff) {
    // ς^n on [cutoff, 1], zero below: a one-sided spot (cutoff 0) or a sharp cone, split
    // exactly where the view ray crosses it.
    const auto e = reader.integer(*spot, r.key_path("spot"), 0, max_order, order_range());
    const auto c = cutoff->number();
    if (!c || !(*c >= -1 && *c < 1)) {
      reader.error(cutoff->position(), r.key_path("cutoff") + ": expected a cosine in [-1, 1)");
    } else if (e) {
      out = Function{al::distribution::compact_spot(static_cast<int>(*e), *c),
                     "spot " + std::to_string(*e) + " cut at " + std::to_string(*c)};
    }
  } else if (spot) {
    if (auto e = reader.integer(*spot, r.key_path("spot"), 0, max_order, order_range() + ", even")) {
      if (*e % 2 != 0)
        reader.error(spot->position(), r.key_path("spot") +
                                           reader.spell(": expected an even exponent (ς^n with n odd is negative "
                                                        "behind the light; add cutoff = 0 for a one-sided spot), got ") +
                                           std::to_string(*e));
      else
        out = Function{al::distribution::spot(static_cast<int>(*e)), "spot " + std::to_string(*e)};
    }
  } else if (leg || pow) {
    const char* key = leg ? "legendre" : "power";
    if (auto c = reader.coefficients(leg ? *leg : *pow, r.key_path(key))) {
      const std::size_t order = c->size() - 1;
      out = Function{series(leg.has_value(), std::move(*c), false),
                     std::string(key) + " order " + std::to_string(order)};
    }
  } else if (pcs) {
    if (auto f = pieces(reader, *pcs, r.key_path("pieces"), false, PowerCheck::none))
      out = Function{std::move(*f), "pieces " + std::to_string(pcs->size())};
  } else if (auto f = fit_file(reader, *file, r.key_path("file"), false, files)) {
    out = Function{to_piecewise_cosine(*f), "file " + file->string(), f->watt_per_sr, f->watt_per_sr < 0};
  }
  r.finish(table_keys, "a distribution table");
  return out;
}

}  // namespace

std::optional<Function> read_phase(Reader& reader, const Value& v, const std::string& path, const FileLoader& files,
                                   PowerCheck check) {
  try {
    return phase(reader, v, path, files, check);
  } catch (const std::invalid_argument& e) {
    reader.error(v.position(), path + ": " + e.what());
    return std::nullopt;
  }
}

std::optional<Function> read_distribution(Reader& reader, const Value& v, const std::string& path,
                                          const FileLoader& files) {
  try {
    return distribution(reader, v, path, files);
  } catch (const std::invalid_argument& e) {
    reader.error(v.position(), path + ": " + e.what());
    return std::nullopt;
  }
}

}  // namespace haze::input
