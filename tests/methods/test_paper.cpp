// The paper's closed form (eq. 22, 29-30) against independent quadratures:
//  - eq. 29 alone against Gauss-Legendre in long double of ∫ e^{av} v^n/(v²+1)^m dv;
//  - the whole method against composite Gauss-Legendre in the light angle θ (double), where
//    the integrand e^{-σt(t+d)} Φ(-sin θ) D(d_el sin θ + d_c cos θ)/h is smooth.
// Gated only where the paper's form is well-conditioned (low order, small H); the chart of
// its error by order is DISABLED_PaperMethod.ErrorTableByOrder (run with
// --gtest_also_run_disabled_tests).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/methods/registry.hpp"
#include "haze/methods/paper.hpp"

namespace haze::methods {
using namespace haze::airlight;
namespace {

// n-point Gauss-Legendre nodes and weights on [-1, 1], Newton on P_n in long double.
struct GaussRule {
  std::vector<long double> x, w;
};

GaussRule gauss_legendre(int n) {
  GaussRule r;
  r.x.resize(n);
  r.w.resize(n);
  const long double pi = 3.141592653589793238462643383279502884L;
  for (int i = 0; i < n; ++i) {
    long double x = std::cos(pi * (i + 0.75L) / (n + 0.5L));
    long double dp = 0;
    for (int it = 0; it < 100; ++it) {
      long double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k) {
        const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1);
      const long double dx = p1 / dp;
      x -= dx;
      if (std::fabs(dx) < 1e-19L) break;
    }
    r.x[i] = x;
    r.w[i] = 2 / ((1 - x * x) * dp * dp);
  }
  return r;
}

const GaussRule& rule32() {
  static const GaussRule r = gauss_legendre(32);
  return r;
}

// ∫_{va}^{vb} e^{av} v^n/(v²+1)^m dv, 16 panels × 32 nodes, long double.
long double quad_v(double a, double va, double vb, int m, int n) {
  const auto& g = rule32();
  const int panels = 16;
  long double sum = 0;
  for (int p = 0; p < panels; ++p) {
    const long double lo = va + (vb - va) * static_cast<long double>(p) / panels;
    const long double hi = va + (vb - va) * static_cast<long double>(p + 1) / panels;
    for (std::size_t i = 0; i < g.x.size(); ++i) {
      const long double v = 0.5L * (lo + hi) + 0.5L * (hi - lo) * g.x[i];
      sum += 0.5L * (hi - lo) * g.w[i] * std::exp(a * v) * std::pow(v, n) /
             std::pow(v * v + 1, m);
    }
  }
  return sum;
}

// A(t0, t1) by composite Gauss-Legendre in θ = atan((t - x_h)/h); with unit_weights the
// integrand's Φ·D is replaced by 1 (the isotropic integral, for the bound B of conventions §3).
double quad_segment(const RayLightGeometry& g, const CosinePolynomial& phase,
                    const CosinePolynomial& dist, double sigma_t, double t0, double t1,
                    bool unit_weights = false) {
  const double ta = std::atan((t0 - g.x_h) / g.h);
  const double tb = std::isinf(t1) ? std::numbers::pi / 2 : std::atan((t1 - g.x_h) / g.h);
  // Panel ends: uniform, plus geometric grading toward θ = π/2 for an infinite segment.
  std::vector<double> ends;
  const int uniform = 48;
  const double top = std::isinf(t1) ? ta + 0.5 * (tb - ta) : tb;
  for (int i = 0; i <= uniform; ++i) ends.push_back(ta + (top - ta) * i / uniform);
  if (std::isinf(t1)) {
    double gap = tb - top;
    for (int i = 0; i < 40; ++i) {
      gap *= 0.5;
      ends.push_back(tb - gap);
    }
  }
  const auto& r = rule32();
  long double sum = 0;
  for (std::size_t p = 0; p + 1 < ends.size(); ++p) {
    const double lo = ends[p], hi = ends[p + 1];
    for (std::size_t i = 0; i < r.x.size(); ++i) {
      const double th = 0.5 * (lo + hi) + 0.5 * (hi - lo) * static_cast<double>(r.x[i]);
      const double t = g.x_h + g.h * std::tan(th);
      const double d = g.h / std::cos(th);
      const double w = unit_weights
                           ? 1.0
                           : phase(-std::sin(th)) * dist(g.d_el * std::sin(th) + g.d_c * std::cos(th));
      sum += 0.5L * (hi - lo) * r.w[i] * std::exp(-sigma_t * (t + d)) * w;
    }
  }
  return static_cast<double>(sum / g.h);
}

RayLightGeometry make_geometry(double h, double x_h, double d_el, double d_c) {
  RayLightGeometry g;
  g.h = h;
  g.x_h = x_h;
  g.d_el = d_el;
  g.d_c = d_c;
  g.d_light = std::hypot(h, x_h);
  return g;
}

// Mixed error of conventions §3.
double mixed_error(double got, double ref, double bound) {
  return std::abs(got - ref) / (std::abs(ref) + 1e-3 * bound);
}

TEST(PaperMethod, EFunctionMatchesBothFormsOfEq30) {
  // E(a,v,j) = Re(i^j e^{-ia} Ei(av + ia)) for any j; i0, i1 from an arbitrary complex value.
  const double a = -0.7;
  const std::complex<double> ei(0.3, -1.1);
  const double i0 = std::sin(a) * ei.real() - std::cos(a) * ei.imag();
  const double i1 = std::cos(a) * ei.real() + std::sin(a) * ei.imag();
  const std::complex<double> I(0, 1);
  for (int j = -7; j <= 7; ++j) {
    const double direct = (std::pow(I, j) * std::exp(-I * a) * ei).real();
    EXPECT_NEAR(paper_e_function(i0, i1, j), direct, 1e-15) << j;
  }
}

TEST(PaperMethod, Eq29MatchesQuadrature) {
  // Gated on low order (m ≤ 3) in the range eq. 22 uses (n ≤ 2m - 2), |a|·v_b ≤ 6. Elsewhere
  // (larger m, n > 2m - 2, small |a|) the third line's e^{av}/a · s!/(-a)^s terms and the
  // first line's a^q/q!·E terms cancel catastrophically: printed, not gated (a 50-digit mpmath
  // port of the same formula agrees with quadrature to 1e-22 there, so the loss is the
  // formula's conditioning, not a wrong formula).
  double worst = 0, worst_outside = 0;
  for (const double a : {-0.05, -0.5, -1.0, -3.0}) {
    for (const auto& [va, vb] : {std::pair{0.1, 0.9}, std::pair{0.5, 2.0}, std::pair{0.05, 1.0}}) {
      for (int m = 1; m <= 6; ++m) {
        for (int n = 0; n <= 2 * m + 2; ++n) {
          const double got = paper_antiderivative(a, vb, m, n) - paper_antiderivative(a, va, m, n);
          const long double ref = quad_v(a, va, vb, m, n);
          const double e = std::abs(got - static_cast<double>(ref)) / std::abs(static_cast<double>(ref));
          if (n <= 2 * m - 2 && m <= 3) {
            worst = std::max(worst, e);
            EXPECT_LE(e, 1e-10) << "a=" << a << " [" << va << "," << vb << "] m=" << m << " n=" << n;
          } else {
            worst_outside = std::max(worst_outside, e);
          }
        }
      }
    }
  }
  std::printf("eq. 29 vs long-double Gauss-Legendre, m <= 6, |a| <= 3: worst %.2e for m <= 3, "
              "n <= 2m-2; %.2e elsewhere (n <= 2m+2)\n", worst, worst_outside);
}

TEST(PaperMethod, Eq29ThirdLineVanishesForProperFractions) {
  // For n ≤ 2m - 2 (all of eq. 22's integrals) line 3 is zero in exact arithmetic: dropping
  // it keeps agreement with quadrature, and even at small |a| and m = 6, where the printed
  // form has lost every digit.
  for (const double a : {-0.05, -1.0}) {
    for (int m = 1; m <= 6; ++m) {
      for (int n = 0; n <= 2 * m - 2; ++n) {
        const double got = paper_antiderivative_without_line3(a, 2.0, m, n) -
                           paper_antiderivative_without_line3(a, 0.5, m, n);
        const double ref = static_cast<double>(quad_v(a, 0.5, 2.0, m, n));
        EXPECT_LE(std::abs(got - ref), 1e-10 * std::abs(ref)) << a << " " << m << " " << n;
      }
    }
  }
}

TEST(PaperMethod, Eq29LimitAtInfinity) {
  // F(∞) - F(v) against quadrature over [v, v + 60/|a|] (the tail beyond is below 1e-26).
  for (const double a : {-0.5, -1.0, -2.0}) {
    for (int m = 1; m <= 4; ++m) {
      for (int n = 0; n <= 2 * m - 2; ++n) {
        const double v = 0.3;
        const double got = paper_antiderivative_at_infinity(a, m, n) - paper_antiderivative(a, v, m, n);
        const double ref = static_cast<double>(quad_v(a, v, v + 60.0 / -a, m, n));
        EXPECT_LE(std::abs(got - ref), 1e-11 * std::abs(ref)) << a << " " << m << " " << n;
      }
    }
  }
}

TEST(PaperMethod, FactoryName) {
  const auto method = make_paper_method();
  EXPECT_EQ(method->name(), "paper");
}

// Low-order media and lights where the paper's form is well-conditioned: total order ≤ 2,
// H in [0.1, 1], segments starting at most one h past the foot of the perpendicular
// (H·v_a ≤ 2.5). See DISABLED_ErrorTableByOrder for how fast this degrades elsewhere.
TEST(PaperMethod, MatchesQuadratureWhenWellConditioned) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const std::vector<double> b1 = {1.0, 0.5};
  const std::vector<std::pair<CosinePolynomial, CosinePolynomial>> cases = {
      {phase::isotropic(), distribution::isotropic()},
      {phase::linear_anisotropic(0.8), distribution::isotropic()},
      {phase::rayleigh(), distribution::isotropic()},
      {phase::isotropic(), distribution::spot(2)},
      {phase::linear_anisotropic(-0.6), distribution::legendre(b1)},
  };
  double worst = 0;
  for (const auto& [ph, di] : cases) {
    PaperMethod method;
    for (int trial = 0; trial < 40; ++trial) {
      const double h = 0.5 + 2.0 * uni(rng);
      const double x_h = -2.0 + 6.0 * uni(rng);
      const double ang = 2 * std::numbers::pi * uni(rng);
      const double z = -1 + 2 * uni(rng);  // axis = (d_el, d_c, ±sqrt(1 - d_el² - d_c²))
      const double s = std::sqrt(1 - z * z);
      const auto g = make_geometry(h, x_h, s * std::cos(ang), s * std::sin(ang));
      method.prepare(g, ph, di);
      const double sigma_t = (0.1 + 0.9 * uni(rng)) / h;  // H in [0.1, 1]
      const double t0 = std::max(0.0, x_h + h * (-3.0 + 4.0 * uni(rng)));
      const double t1 = t0 + 0.1 + 4.0 * uni(rng);
      const double got = method.evaluate(sigma_t, t0, t1);
      const double ref = quad_segment(g, ph, di, sigma_t, t0, t1);
      const double bound = quad_segment(g, ph, di, sigma_t, t0, t1, true) * ph.max_abs() * di.max_abs();
      const double e = mixed_error(got, ref, bound);
      worst = std::max(worst, e);
      EXPECT_LE(e, 1e-9) << "trial " << trial << " order " << ph.order() << "+" << di.order();
    }
    EXPECT_EQ(method.non_finite_count(), 0u);
  }
  std::printf("paper vs theta quadrature, total order <= 2, H in [0.1, 1]: worst mixed error %.2e\n",
              worst);
}

TEST(PaperMethod, InfiniteSegment) {
  // t1 = ∞ through the v → ∞ limit of eq. 29 (order 2, H = 0.3: well-conditioned).
  const auto g = make_geometry(1.0, 0.5, 0.3, 0.4);
  for (const auto& [ph, di] : {std::pair{phase::rayleigh(), distribution::isotropic()},
                               std::pair{phase::isotropic(), distribution::spot(2)}}) {
    PaperMethod method;
    method.prepare(g, ph, di);
    const double sigma_t = 0.3;
    const double inf = std::numeric_limits<double>::infinity();
    const double got = method.evaluate(sigma_t, 0.2, inf);
    const double ref = quad_segment(g, ph, di, sigma_t, 0.2, inf);
    EXPECT_LE(std::abs(got - ref), 1e-10 * std::abs(ref));
    EXPECT_EQ(method.non_finite_count(), 0u);
  }
}

TEST(PaperMethod, DegenerateInputsAreFiniteAndCounted) {
  const auto g = make_geometry(1.0, 0.5, 0.3, 0.4);
  PaperMethod method;
  method.prepare(g, phase::rayleigh(), distribution::spot(2));
  EXPECT_EQ(method.evaluate(0.5, 1.0, 1.0), 0.0);  // zero-length segment
  EXPECT_EQ(method.evaluate(0.5, 2.0, 1.0), 0.0);  // reversed
  // σt = 0: a = 0 makes 1/a and Ei(0) non-finite; the method returns 0 and counts it.
  const double v = method.evaluate(0.0, 0.0, 3.0);
  EXPECT_TRUE(std::isfinite(v));
  EXPECT_EQ(method.non_finite_count(), 1u);
  // Huge optical depth: whatever the formula gives, it is finite.
  for (const double s : {1e3, 1e6, 1e300}) {
    const double x = method.evaluate(s, 0.0, 10.0);
    EXPECT_TRUE(std::isfinite(x)) << s;
  }
}

// Chart, not a gate: worst mixed error per total order 0..20 at several H. Segments: h in
// [0.5, 2.5], x_h in [-2, 4], t0 in [0, 3], length in [0.1, 4.1], random light axis; the
// order is split between an HG phase (g = 0.5) and a Legendre light b_n = 0.7^n. Printed for
// the method as printed and without eq. 29's vanishing third line.
TEST(PaperMethod, DISABLED_ErrorTableByOrder) {
 for (const bool skip_line3 : {false, true}) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const std::vector<double> Hs = {1e-3, 1e-2, 0.1, 1.0, 3.0, 10.0};
  std::printf("worst mixed error of 'paper'%s vs theta quadrature, 24 segments per cell\n",
              skip_line3 ? " without eq. 29 line 3" : " as printed");
  std::printf("order |");
  for (double H : Hs) std::printf("  H=%-8g", H);
  std::printf("\n");
  for (int order = 0; order <= 20; ++order) {
    std::printf("%5d |", order);
    for (const double H : Hs) {
      double worst = 0;
      for (int trial = 0; trial < 24; ++trial) {
        // Split the order between an HG phase (g = 0.5) and a Legendre light with b_n = 0.7^n.
        const int p = trial % (order + 1);
        const int q = order - p;
        const auto ph = phase::henyey_greenstein(0.5, p);
        std::vector<double> b(q + 1);
        for (int n = 0; n <= q; ++n) b[n] = std::pow(0.7, n);
        const auto di = distribution::legendre(b);
        const double h = 0.5 + 2.0 * uni(rng);
        const double ang = 2 * std::numbers::pi * uni(rng);
        const double z = -1 + 2 * uni(rng);
        const double s = std::sqrt(1 - z * z);
        const auto g = make_geometry(h, -2.0 + 6.0 * uni(rng), s * std::cos(ang), s * std::sin(ang));
        PaperMethod method(skip_line3);
        method.prepare(g, ph, di);
        const double sigma_t = H / h;
        const double t0 = 3.0 * uni(rng);
        const double t1 = t0 + 0.1 + 4.0 * uni(rng);
        const double got = method.evaluate(sigma_t, t0, t1);
        const double ref = quad_segment(g, ph, di, sigma_t, t0, t1);
        const double bound = quad_segment(g, ph, di, sigma_t, t0, t1, true) * ph.max_abs() * di.max_abs();
        worst = std::max(worst, mixed_error(got, ref, bound));
      }
      std::printf("  %-10.1e", worst);
    }
    std::printf("\n");
  }
 }
  SUCCEED();
}

}  // namespace
}  // namespace haze::methods
