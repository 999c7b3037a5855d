// The default batched evaluation and the closed-form isotropic integral used for error bounds.
#include "haze/airlight/method.hpp"
#include <cassert>

#include <cmath>
#include <complex>

#include "haze/airlight/moments.hpp"

namespace haze::airlight {

void SegmentMethod::evaluate_batch(double sigma_t, std::span<const double> t0,
                                   std::span<const double> t1, std::span<double> out) {
  assert(t0.size() == out.size() && t1.size() == out.size() && "evaluate_batch: spans of unequal length");
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = evaluate(sigma_t, t0[i], t1[i]);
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
