#pragma once
// The segment integral and the methods that evaluate it.
//
// For a ray x(t) = eye + t·dir, one point light and one colour channel of a homogeneous
// medium, every method computes the reduced air-light integral (conventions §1)
//
//   A(t0, t1) = ∫_{t0}^{t1} e^{-σt t} Φ(μ(t)) D(ς(t)) e^{-σt d(t)} / d(t)² dt     [1/(sr·length)]
//
// so that the single-scattered radiance of the segment is σs · I · A. t1 may be +∞.
// The split lets a caller share one prepare() across a ray's lit intervals and across
// colour channels (only σt differs per channel).
#include <memory>
#include <span>
#include <string>
#include <string_view>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/geometry.hpp"

namespace haze::airlight {

class SegmentMethod {
 public:
  virtual ~SegmentMethod() = default;
  // Method name as used on the command line ("closed-form", "paper", "gauss:16", ...; the
  // names are made by haze::methods::make_method, methods/include/haze/methods/registry.hpp).
  virtual std::string name() const = 0;
  // Per-(ray, light) setup. phase and distribution must outlive the following evaluate()
  // calls. Allocation happens here only when a larger order than before is seen.
  virtual void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
                       const CosinePolynomial& distribution) = 0;
  // A(t0, t1) for extinction sigma_t ≥ 0, 0 ≤ t0 ≤ t1 ≤ +∞. Never NaN or Inf for valid input.
  virtual double evaluate(double sigma_t, double t0, double t1) = 0;
  // Empty when this method can evaluate the given phase and distribution (every method but
  // those restricted to special cases: sun2005 takes isotropic Φ and D only); otherwise a
  // sentence saying what it accepts. Callers that sweep inputs (haze study) check it before
  // prepare(); prepare() on such inputs throws std::invalid_argument with that sentence (the
  // input is outside the method's model, not a numerical domain: the one case where a
  // method's prepare() throws), which haze airlight reports as the query's error.
  virtual std::string unsupported(const CosinePolynomial& /*phase*/,
                                  const CosinePolynomial& /*distribution*/) const {
    return {};
  }
  // Batched form: out[i] = A(t0[i], t1[i]) for one sigma_t. Default loops over evaluate().
  virtual void evaluate_batch(double sigma_t, std::span<const double> t0,
                              std::span<const double> t1, std::span<double> out);
};

// The upper bound B of conventions §3 divided by σs·I:
//   ∫_{t0}^{t1} e^{-σt t} e^{-σt d}/d² dt · max|Φ| · max|D|.
// Computed in closed form (the isotropic case).
double segment_bound(const RayLightGeometry& geometry, double sigma_t, double t0, double t1,
                     double max_phase, double max_distribution);

// ∫_{t0}^{t1} e^{-σt t} e^{-σt d}/d² dt: the isotropic reduced integral, in closed form.
double isotropic_integral(const RayLightGeometry& geometry, double sigma_t, double t0, double t1);

}  // namespace haze::airlight
