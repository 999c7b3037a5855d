// The batched interfaces take their lanes as spans that must all have one length: the debug
// asserts of SegmentMethod::evaluate_batch (method.cpp), ClosedFormMethod::evaluate_batch (both
// forms, closed_form.cpp) and PiecewiseMethod::evaluate_batch (piecewise.cpp) stop a call with a
// short t0, t1 or σt span (which would read past its end) instead of returning garbage. Death
// tests, so only where assert is active: the Release build (tools/build) defines NDEBUG and
// skips them, saying so; a Debug build (-DCMAKE_BUILD_TYPE=Debug) runs them. The calls with
// equal lengths run in every build and must return what evaluate() returns.
#include <gtest/gtest.h>

#include <span>
#include <string>
#include <vector>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/geometry.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/piecewise.hpp"

namespace {

using namespace haze::airlight;

// A method that keeps SegmentMethod's default evaluate_batch: A = σt + t1 - t0.
class Linear final : public SegmentMethod {
 public:
  std::string name() const override { return "linear"; }
  void prepare(const RayLightGeometry&, const CosinePolynomial&, const CosinePolynomial&) override {}
  double evaluate(double sigma_t, double t0, double t1) override { return sigma_t + t1 - t0; }
};

const RayLightGeometry geometry = ray_light_geometry({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {0, -1, 0});
const std::vector<double> sigma{0.1, 0.2, 0.3}, t0{0, 1, 2}, t1{1, 2, 5}, t1_short{1, 2};

TEST(BatchAsserts, EqualSpansGiveTheScalarValues) {
  std::vector<double> out(3);
  Linear linear;
  linear.evaluate_batch(0.5, t0, t1, out);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(out[i], linear.evaluate(0.5, t0[i], t1[i]));
  const CosinePolynomial phase = phase::rayleigh(), light = distribution::spot(4);
  ClosedFormMethod closed;
  closed.prepare(geometry, phase, light);
  closed.evaluate_batch(std::span<const double>(sigma), t0, t1, out);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], closed.evaluate(sigma[i], t0[i], t1[i]), 1e-15 * out[i]);
  PiecewiseMethod piecewise;
  piecewise.prepare(geometry, phase, light);
  piecewise.evaluate_batch(sigma, t0, t1, out);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(out[i], closed.evaluate(sigma[i], t0[i], t1[i]), 1e-15 * out[i]);
}

TEST(BatchAssertsDeathTest, UnequalSpansStopTheCall) {
#ifdef NDEBUG
  GTEST_SKIP() << "NDEBUG is defined (Release build): the span-length asserts are compiled out";
#else
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  std::vector<double> out(3);
  const CosinePolynomial phase = phase::rayleigh(), light = distribution::spot(4);
  Linear linear;
  EXPECT_DEATH(linear.evaluate_batch(0.5, t0, t1_short, out), "spans of unequal length");
  ClosedFormMethod closed;
  closed.prepare(geometry, phase, light);
  EXPECT_DEATH(closed.evaluate_batch(std::span<const double>(sigma), t0, t1_short, out),
               "spans of unequal length");
  EXPECT_DEATH(closed.evaluate_batch(std::span<const double>(t1_short), t0, t1, out),
               "spans of unequal length");
  EXPECT_DEATH(closed.evaluate_batch(0.5, t0, t1_short, out), "spans of unequal length");
  // A one-sided spot: PiecewiseMethod's own loop (plain polynomials go to the closed form's).
  PiecewiseMethod piecewise;
  piecewise.prepare(geometry, phase, distribution::compact_spot(4, 0));
  EXPECT_DEATH(piecewise.evaluate_batch(sigma, t1_short, t1, out), "spans of unequal length");
  EXPECT_DEATH(piecewise.evaluate_batch(t1_short, t0, t1, out), "spans of unequal length");
#endif
}

}  // namespace
