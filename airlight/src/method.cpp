// Method factory and the closed-form isotropic integral used for error bounds.
#include "haze/airlight/method.hpp"
#include <cassert>

#include <charconv>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <utility>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/moments.hpp"
#include "haze/airlight/numerical.hpp"
#include "haze/airlight/paper.hpp"
#include "haze/airlight/sun2005.hpp"
#include "haze/airlight/taylor2009.hpp"

namespace haze::airlight {

void SegmentMethod::evaluate_batch(double sigma_t, std::span<const double> t0,
                                   std::span<const double> t1, std::span<double> out) {
  assert(t0.size() == out.size() && t1.size() == out.size() && "evaluate_batch: spans of unequal length");
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = evaluate(sigma_t, t0[i], t1[i]);
}

std::unique_ptr<SegmentMethod> make_method(std::string_view name) {
  if (name == "closed-form") return std::make_unique<ClosedFormMethod>();
  if (name == "paper") return make_paper_method();
  if (name == "sun2005") return make_sun2005_method(512);
  // Numerical methods: "<family>:<n>", n a positive integer (numerical.hpp).
  static constexpr std::pair<std::string_view, NumericalKind> families[] = {
      {"gauss", NumericalKind::gauss},
      {"raymarch", NumericalKind::raymarch},
      {"raymarch-angle", NumericalKind::raymarch_angle},
      {"mc", NumericalKind::mc_equiangular},
      {"mc-equiangular", NumericalKind::mc_equiangular},
      {"mc-distance", NumericalKind::mc_distance},
      {"mc-mis", NumericalKind::mc_mis},
  };
  // Positive integer after "family:" within [1, max_n], or a usage error naming the range.
  auto count_after = [name](std::string_view count, int lo, int max_n) {
    long long n = 0;
    const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
    if (count.empty() || ec != std::errc() || end != count.data() + count.size() || n < lo || n > max_n)
      throw std::invalid_argument("method '" + std::string(name) + "': the count after ':' must be an integer in " +
                                  std::to_string(lo) + ".." + std::to_string(max_n) + ", got '" +
                                  std::string(count) + "'");
    return static_cast<int>(n);
  };
  const auto colon = name.find(':');
  if (colon != std::string_view::npos) {
    const std::string_view family = name.substr(0, colon), count = name.substr(colon + 1);
    // Sun et al. 2005 with an N × N table of F(u, v); Pegoraro et al. 2009 with K Taylor terms.
    if (family == "sun2005") return make_sun2005_method(count_after(count, 2, 4096));
    if (family == "taylor") return make_taylor2009_method(count_after(count, 1, 8));
    for (const auto& [fname, kind] : families) {
      if (family != fname) continue;
      const int max_n = kind == NumericalKind::gauss ? 4096 : 1 << 24;
      long long n = 0;
      const auto [end, ec] = std::from_chars(count.data(), count.data() + count.size(), n);
      if (count.empty() || ec != std::errc() || end != count.data() + count.size() || n < 1 ||
          n > max_n)
        throw std::invalid_argument("method '" + std::string(name) + "': the count after ':' must be an integer in 1.." +
                                    std::to_string(max_n) + ", got '" + std::string(count) + "'");
      return make_numerical_method(kind, static_cast<int>(n));
    }
  }
  throw std::invalid_argument("unknown method '" + std::string(name) +
                              "' (expected one of: closed-form, paper, gauss:N, raymarch:N, "
                              "raymarch-angle:N, mc:N, mc-equiangular:N, mc-distance:N, mc-mis:N, "
                              "sun2005, sun2005:N, taylor:K)");
}

double isotropic_integral(const RayLightGeometry& geometry, double sigma_t, double t0, double t1) {
  if (!(t1 > t0)) return 0;
  const SegmentEnds ends = segment_ends(geometry, sigma_t, t0, t1);
  std::complex<double> m0;
  MomentWorkspace ws;
  trig_moments(ends, std::span(&m0, 1), ws);
  const double m = m0.real();
  return m > 0 ? std::exp(ends.log_prefactor + std::log(m)) : 0.0;
}

double segment_bound(const RayLightGeometry& geometry, double sigma_t, double t0, double t1,
                     double max_phase, double max_distribution) {
  return isotropic_integral(geometry, sigma_t, t0, t1) * max_phase * max_distribution;
}

}  // namespace haze::airlight
