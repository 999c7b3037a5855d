// Method names (registry.hpp).
#include "haze/methods/registry.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

#include "haze/airlight/closed_form.hpp"
#include "haze/methods/auto.hpp"
#include "haze/methods/numerical.hpp"
#include "haze/methods/paper.hpp"
#include "haze/methods/quadrature.hpp"
#include "haze/methods/sun2005.hpp"
#include "haze/methods/taylor2009.hpp"

namespace haze::methods {

namespace {

constexpr std::string_view kNames =
    "closed-form, closed-form:TOL, paper, gauss:N, raymarch:N, raymarch-angle:N, mc:N, mc-equiangular:N, "
    "mc-distance:N, mc-mis:N, sun2005, sun2005:N, taylor:K, graded:TOL, graded-m:M[/M/M], gk:TOL, auto:TOL";

[[noreturn]] void bad_parameter(std::string_view name, std::string_view what, std::string_view got) {
  throw std::invalid_argument("method '" + std::string(name) + "': the " + std::string(what) + ", got '" +
                              std::string(got) + "'");
}

// The integer after "family:" within [lo, hi], or a usage error naming the range.
int count_after(std::string_view name, std::string_view count, int lo, int hi) {
  long long n = 0;
  const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
  if (count.empty() || ec != std::errc() || end != count.data() + count.size() || n < lo || n > hi)
    bad_parameter(name, "count after ':' must be an integer in " + std::to_string(lo) + ".." + std::to_string(hi),
                  count);
  return static_cast<int>(n);
}

// The number after "family:" within [lo, hi] ("1e-6", "0.001", "2.5"), or a usage error.
double number_after(std::string_view name, std::string_view text, double lo, double hi, std::string_view what) {
  double x = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !(x >= lo && x <= hi)) {
    char range[64];
    std::snprintf(range, sizeof range, " after ':' must be a number in [%g, %g]", lo, hi);
    bad_parameter(name, std::string(what) + range, text);
  }
  return x;
}

}  // namespace

std::unique_ptr<airlight::SegmentMethod> make_method(std::string_view name) {
  if (name == "closed-form") return std::make_unique<airlight::ClosedFormMethod>();
  if (name == "paper") return make_paper_method();
  if (name == "sun2005") return make_sun2005_method(512);
  static constexpr std::pair<std::string_view, NumericalKind> families[] = {
      {"gauss", NumericalKind::gauss},
      {"raymarch", NumericalKind::raymarch},
      {"raymarch-angle", NumericalKind::raymarch_angle},
      {"mc", NumericalKind::mc_equiangular},
      {"mc-equiangular", NumericalKind::mc_equiangular},
      {"mc-distance", NumericalKind::mc_distance},
      {"mc-mis", NumericalKind::mc_mis},
  };
  if (name == "graded" || name == "gk" || name == "auto")
    throw std::invalid_argument("method '" + std::string(name) + "' needs a tolerance: '" + std::string(name) +
                                ":1e-6', or a tolerance beside it (haze airlight's \"tol\", haze render's --tolerance)");
  const auto colon = name.find(':');
  if (colon != std::string_view::npos) {
    const std::string_view family = name.substr(0, colon), param = name.substr(colon + 1);
    // Sun et al. 2005 with an N × N table of F(u, v); Pegoraro et al. 2009 with K Taylor terms.
    if (family == "sun2005") return make_sun2005_method(count_after(name, param, 2, 4096));
    if (family == "taylor") return make_taylor2009_method(count_after(name, param, 1, 8));
    if (family == "auto") return std::make_unique<AutoMethod>(number_after(name, param, 1e-14, 0.1, "tolerance"));
    if (family == "closed-form")
      return std::make_unique<airlight::ClosedFormMethod>(number_after(name, param, 1e-14, 0.1, "tolerance"));
    if (family == "graded") return make_quadrature_method(QuadratureKind::graded, number_after(name, param, 1e-14, 0.1, "tolerance"));
    if (family == "graded-m") {
      // One multiplier for every panel kind, or near/middle/far.
      GradedMultipliers m;
      const auto slash = param.find('/'), slash2 = param.rfind('/');
      if (slash == std::string_view::npos) {
        m.near = m.middle = m.far = number_after(name, param, 0.1, 20, "multiplier");
      } else {
        m.near = number_after(name, param.substr(0, slash), 0.1, 20, "near multiplier");
        m.middle = number_after(name, param.substr(slash + 1, slash2 - slash - 1), 0.1, 20, "middle multiplier");
        m.far = number_after(name, param.substr(slash2 + 1), 0.1, 20, "far multiplier");
      }
      return make_graded_method_with_multipliers(m);
    }
    if (family == "gk") return make_quadrature_method(QuadratureKind::adaptive_kronrod, number_after(name, param, 1e-14, 0.1, "tolerance"));
    for (const auto& [fname, kind] : families)
      if (family == fname)
        return make_numerical_method(kind, count_after(name, param, 1, kind == NumericalKind::gauss ? 4096 : 1 << 24));
  }
  throw std::invalid_argument("unknown method '" + std::string(name) + "' (expected one of: " + std::string(kNames) +
                              ")");
}

std::string with_tolerance(std::string_view method, double tol) {
  if (!(tol >= 1e-14 && tol <= 0.1)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "tol must be a number in [1e-14, 0.1], got %g", tol);
    throw std::invalid_argument(buf);
  }
  const std::string name(method);
  if (method == "closed-form" || method == "graded" || method == "gk" || method == "auto") {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%s:%.17g", name.c_str(), tol);
    return buf;
  }
  const std::string_view family = method.substr(0, method.find(':'));
  if (family == "closed-form" || family == "graded" || family == "gk" || family == "graded-m" || family == "auto")
    throw std::invalid_argument("method '" + name + "' names its tolerance already; give '" + std::string(family) +
                                "' with a tolerance, or the method alone");
  make_method(method);  // an unknown name gets the list of names
  throw std::invalid_argument("method '" + name +
                              "' takes no tolerance (its accuracy is what its count buys); "
                              "closed-form, graded, gk and auto take one");
}

std::unique_ptr<airlight::PiecewiseMethod> make_piecewise_method(std::string_view name) {
  // The constructor calls the factory once, so an unknown name throws here.
  return std::make_unique<airlight::PiecewiseMethod>([n = std::string(name)] { return make_method(n); });
}

}  // namespace haze::methods
