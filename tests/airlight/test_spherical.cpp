// Spherical-harmonic distributions (spherical.hpp): the Schmidt functions against the standard
// library's associated Legendre functions, exact projections by product quadrature, the
// addition theorem against Legendre polynomials, closed-form low-degree cases, and the great
// circle coefficients against brute-force evaluation and against trig_coefficients (zonal).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/gauss_legendre.hpp"
#include "haze/airlight/spherical.hpp"

namespace {

using haze::Vec3;
using haze::airlight::CircleWorkspace;
using haze::airlight::LightFrame;
using haze::airlight::SphericalHarmonics;
using cplx = std::complex<double>;
constexpr double kPi = std::numbers::pi;

std::vector<double> random_coefficients(int n, std::mt19937_64& rng, double decay = 0) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> a(static_cast<std::size_t>(n + 1) * (n + 1));
  for (int l = 0; l <= n; ++l)
    for (int m = -l; m <= l; ++m) a[SphericalHarmonics::index(l, m)] = u(rng) * std::exp(-decay * l);
  return a;
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return haze::normalized(Vec3{g(rng), g(rng), g(rng)});
}

// Σ_{k=-N}^{N} c_k e^{ikθ} with c_{-k} = conj c_k.
double trig_sum(const std::vector<cplx>& c, double theta) {
  double s = c[0].real();
  for (std::size_t k = 1; k < c.size(); ++k) s += 2 * (c[k] * std::polar(1.0, k * theta)).real();
  return s;
}

TEST(Spherical, SchmidtFunctionsMatchStdAssocLegendre) {
  // S_l^m = sqrt((2 − δ_m0)(l−m)!/(l+m)!) P_l^m (std::assoc_legendre has no Condon–Shortley
  // phase either), degrees 0..64, at points including the poles' neighbourhood.
  const int n = 64;
  std::vector<double> q((n + 1) * (n + 2) / 2);
  double worst = 0;
  for (double x : {-1.0, -0.999999, -0.73, -0.2, 0.0, 0.31, 0.5, 0.9, 0.99999, 1.0}) {
    haze::airlight::schmidt_legendre_reduced(n, x, q);
    const double s = std::sqrt(std::max(0.0, 1 - x * x));
    for (int l = 0; l <= n; ++l)
      for (int m = 0; m <= l; ++m) {
        const double norm = std::sqrt((m == 0 ? 1.0 : 2.0) *
                                      std::exp(std::lgamma(l - m + 1.0) - std::lgamma(l + m + 1.0)));
        const double ref = norm * std::assoc_legendre(l, m, x);
        const double got = q[l * (l + 1) / 2 + m] * std::pow(s, m);
        ASSERT_TRUE(std::isfinite(got)) << l << " " << m << " " << x;
        EXPECT_LE(std::abs(got), 1 + 1e-13) << l << " " << m << " " << x;
        worst = std::max(worst, std::abs(got - ref));
      }
  }
  EXPECT_LE(worst, 1e-12);
}

TEST(Spherical, ProjectionRecoversCoefficients) {
  // Exact product quadrature (Gauss–Legendre in cos γ, equispaced in C) of D·Y_l^m recovers
  // a_{l,m}·4π/(2l+1): checks the evaluator, the normalisation and the orthogonality at once.
  std::mt19937_64 rng(19);
  for (int n : {0, 1, 2, 5, 16, 40, 64}) {
    const auto a = random_coefficients(n, rng);
    const SphericalHarmonics d = SphericalHarmonics::from_coefficients(a);
    ASSERT_EQ(d.degree(), n);
    const auto& rule = haze::airlight::gauss_legendre(n + 1);  // exact to degree 2n + 1 in z
    const int nc = 2 * n + 2;                                  // exact for |m + m'| ≤ 2n
    std::vector<double> proj(a.size(), 0.0);
    std::vector<double> q((n + 1) * (n + 2) / 2);
    for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
      const double z = rule.nodes[i], s = std::sqrt(1 - z * z);
      haze::airlight::schmidt_legendre_reduced(n, z, q);
      for (int j = 0; j < nc; ++j) {
        const double c = 2 * kPi * j / nc;
        const double w = rule.weights[i] * 2 * kPi / nc;
        const double f = d(Vec3{s * std::cos(c), s * std::sin(c), z});
        for (int l = 0; l <= n; ++l)
          for (int m = 0; m <= l; ++m) {
            const double sl = q[l * (l + 1) / 2 + m] * std::pow(s, m);
            proj[SphericalHarmonics::index(l, m)] += w * f * sl * std::cos(m * c);
            if (m > 0) proj[SphericalHarmonics::index(l, -m)] += w * f * sl * std::sin(m * c);
          }
      }
    }
    double worst = 0;
    for (int l = 0; l <= n; ++l)
      for (int m = -l; m <= l; ++m) {
        const std::size_t k = SphericalHarmonics::index(l, m);
        worst = std::max(worst, std::abs(proj[k] * (2 * l + 1) / (4 * kPi) - a[k]));
      }
    EXPECT_LE(worst, 1e-12) << "degree " << n;
    EXPECT_NEAR(d.sphere_integral(), 4 * kPi * a[0], 1e-14);
  }
}

TEST(Spherical, AdditionTheoremGivesLegendreAboutAnyAxis) {
  // a_{l,m} = Y_l^m(ω0) for one l gives D(ω) = P_l(ω·ω0): a zonal function about an arbitrary
  // axis, compared with CosinePolynomial's P_l (an independent evaluation).
  std::mt19937_64 rng(7);
  for (int l : {0, 1, 3, 10, 33, 64}) {
    const Vec3 w0 = random_unit(rng);
    std::vector<double> q((l + 1) * (l + 2) / 2);
    haze::airlight::schmidt_legendre_reduced(l, w0.z, q);
    const double s0 = std::hypot(w0.x, w0.y), c0 = std::atan2(w0.y, w0.x);
    std::vector<double> a(static_cast<std::size_t>(l + 1) * (l + 1), 0.0);
    for (int m = 0; m <= l; ++m) {
      const double sl = q[l * (l + 1) / 2 + m] * std::pow(s0, m);
      a[SphericalHarmonics::index(l, m)] = sl * std::cos(m * c0);
      if (m > 0) a[SphericalHarmonics::index(l, -m)] = sl * std::sin(m * c0);
    }
    const SphericalHarmonics d = SphericalHarmonics::from_coefficients(a);
    std::vector<double> b(l + 1, 0.0);
    b[l] = 1;
    const auto pl = haze::airlight::CosinePolynomial::from_legendre(b);
    for (int t = 0; t < 200; ++t) {
      const Vec3 w = random_unit(rng);
      EXPECT_NEAR(d(w), pl(dot(w, w0)), 2e-13) << "l " << l;
    }
  }
}

TEST(Spherical, LowDegreeClosedForms) {
  // Y_1^1 = sin γ cos C = x, Y_1^-1 = y, Y_2^2 = (√3/2) sin²γ cos 2C, Y_2^1 = √3 z sin γ cos C,
  // Y_2^0 = (3z² − 1)/2, Y_3^-3 = (√10/4) sin³γ sin 3C.
  struct Case {
    int l, m;
    double (*f)(double, double);
  };
  const Case cases[] = {
      {1, 1, [](double g, double c) { return std::sin(g) * std::cos(c); }},
      {1, -1, [](double g, double c) { return std::sin(g) * std::sin(c); }},
      {2, 2, [](double g, double c) { return std::sqrt(3.0) / 2 * std::pow(std::sin(g), 2) * std::cos(2 * c); }},
      {2, 1, [](double g, double c) { return std::sqrt(3.0) * std::cos(g) * std::sin(g) * std::cos(c); }},
      {2, 0, [](double g, double) { return (3 * std::pow(std::cos(g), 2) - 1) / 2; }},
      {3, -3, [](double g, double c) { return std::sqrt(10.0) / 4 * std::pow(std::sin(g), 3) * std::sin(3 * c); }},
  };
  for (const Case& k : cases) {
    std::vector<double> a(static_cast<std::size_t>(k.l + 1) * (k.l + 1), 0.0);
    a[SphericalHarmonics::index(k.l, k.m)] = 1;
    const SphericalHarmonics d = SphericalHarmonics::from_coefficients(a);
    for (double g = 0; g <= kPi; g += 0.37)
      for (double c = 0; c < 2 * kPi; c += 0.41)
        EXPECT_NEAR(d.at_angles(g, c), k.f(g, c), 1e-15) << k.l << " " << k.m;
  }
}

TEST(Spherical, PolesAtDegree64AreFiniteAndExact) {
  // At the poles only m = 0 survives: D(±axis) = Σ a_{l,0} (±1)^l. All coefficients 1.
  const int n = 64;
  std::vector<double> a(static_cast<std::size_t>(n + 1) * (n + 1), 1.0);
  const SphericalHarmonics d = SphericalHarmonics::from_coefficients(a);
  EXPECT_NEAR(d(Vec3{0, 0, 1}), n + 1.0, 1e-12);
  EXPECT_NEAR(d(Vec3{0, 0, -1}), 1.0, 1e-12);
  // Beside the poles (sin γ down to 1e-300: (x + iy)^m underflows, nothing overflows), D is
  // within |∇D|·sin γ ≲ 1e4·sin γ of the pole value.
  for (double e : {1e-300, 1e-150, 1e-20, 1e-8}) {
    const double v = d(Vec3{e, e, 1}), w = d(Vec3{e, -e, -1});
    EXPECT_TRUE(std::isfinite(v) && std::isfinite(w));
    EXPECT_NEAR(v, n + 1.0, 1e-12 + 1e4 * e);
    EXPECT_NEAR(w, 1.0, 1e-12 + 1e4 * e);
  }
  EXPECT_DOUBLE_EQ(SphericalHarmonics::from_coefficients({})(Vec3{1, 0, 0}), 0.0);
}

TEST(Spherical, LightFrameLabelsTypeCAngles) {
  // Facing down, C = 0 along +x: C = 90° is +y (counter-clockwise seen from above).
  const LightFrame f{{0, 0, -1}, {1, 0, 0.3}};  // c0's component along the axis is removed
  const Vec3 down = f.local({0, 0, -1}), east = f.local({1, 0, 0}), north = f.local({0, 1, 0});
  EXPECT_NEAR(down.z, 1, 1e-15);
  EXPECT_NEAR(east.x, 1, 1e-15);
  EXPECT_NEAR(north.y, 1, 1e-15);
  EXPECT_NEAR(std::abs(north.x) + std::abs(north.z) + std::abs(east.y), 0, 1e-15);
  // c0 parallel to the axis: still an orthonormal frame.
  const LightFrame g{{0, 0, 1}, {0, 0, 2}};
  const Vec3 u = g.local({0.6, 0.8, 0});
  EXPECT_NEAR(u.x * u.x + u.y * u.y, 1, 1e-15);
  EXPECT_NEAR(u.z, 0, 1e-15);
}

// max |D| on the circle, sampled densely (a lower bound of the true maximum within (Nh)²/8).
double circle_max(const SphericalHarmonics& d, Vec3 a, Vec3 b) {
  double m = 0;
  for (int j = 0; j < 4096; ++j) {
    const double t = 2 * kPi * j / 4096;
    m = std::max(m, std::abs(d(std::cos(t) * a + std::sin(t) * b)));
  }
  return m;
}

TEST(Spherical, CircleCoefficientsMatchBruteForce) {
  // Every degree 0..64: Σ c_k e^{ikθ} equals D(cos θ a + sin θ b) at random θ to 1e-13 of max|D|.
  std::mt19937_64 rng(64);
  std::uniform_real_distribution<double> angle(-10, 10);
  CircleWorkspace ws;
  std::vector<cplx> c;
  double worst = 0;
  for (int n = 0; n <= 64; ++n) {
    const SphericalHarmonics d = SphericalHarmonics::from_coefficients(random_coefficients(n, rng, 0.02));
    const Vec3 a = random_unit(rng);
    const Vec3 b = haze::normalized(cross(a, random_unit(rng)));
    haze::airlight::circle_coefficients(d, a, b, c, ws);
    ASSERT_EQ(c.size(), static_cast<std::size_t>(n + 1));
    EXPECT_EQ(c[0].imag(), 0.0);
    const double peak = circle_max(d, a, b);
    for (int t = 0; t < 50; ++t) {
      const double th = angle(rng);
      const double err = std::abs(trig_sum(c, th) - d(std::cos(th) * a + std::sin(th) * b)) / peak;
      worst = std::max(worst, err);
      ASSERT_LE(err, 1e-13) << "degree " << n << " theta " << th;
    }
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", worst);
  RecordProperty("worst_relative_error", buf);
}

TEST(Spherical, CircleCoefficientsLowDegreeByHand) {
  // D = 1 + x + 2y on the circle a = x̂, b = ŷ: 1 + cos θ + 2 sin θ, so c_0 = 1, c_1 = 1/2 − i.
  std::vector<double> a(4, 0.0);
  a[0] = 1;
  a[SphericalHarmonics::index(1, 1)] = 1;
  a[SphericalHarmonics::index(1, -1)] = 2;
  CircleWorkspace ws;
  std::vector<cplx> c;
  haze::airlight::circle_coefficients(SphericalHarmonics::from_coefficients(a), {1, 0, 0}, {0, 1, 0}, c, ws);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(std::abs(c[0] - cplx(1, 0)), 0, 1e-15);
  EXPECT_NEAR(std::abs(c[1] - cplx(0.5, -1)), 0, 1e-15);
}

TEST(Spherical, ZonalCaseMatchesTrigCoefficients) {
  // a_{l,0} = b_l: ray_light_coefficients equals trig_coefficients of the CosinePolynomial with
  // α = axis·v, β = axis·e_c (closed_form.cpp), for random frames, rays and degrees to 64.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  CircleWorkspace ws;
  std::vector<cplx> c, ref;
  std::vector<double> scratch;
  for (int n : {0, 1, 2, 3, 7, 8, 9, 16, 31, 32, 50, 64}) {
    std::vector<double> b(n + 1);
    for (double& x : b) x = u(rng);
    b[0] = 1;
    const auto poly = haze::airlight::CosinePolynomial::from_legendre(b);
    const SphericalHarmonics d = SphericalHarmonics::zonal(b);
    ASSERT_TRUE(d.is_zonal());
    for (int t = 0; t < 10; ++t) {
      const LightFrame frame{random_unit(rng), random_unit(rng)};
      const Vec3 e_c = random_unit(rng);
      const Vec3 v = haze::normalized(cross(e_c, random_unit(rng)));
      haze::airlight::ray_light_coefficients(d, frame, e_c, v, c, ws);
      haze::airlight::trig_coefficients(poly, dot(frame.axis, v), dot(frame.axis, e_c), ref, scratch);
      ASSERT_EQ(c.size(), ref.size());
      const double peak = poly.max_abs();
      for (std::size_t k = 0; k < ref.size(); ++k)
        EXPECT_LE(std::abs(c[k] - ref[k]), 1e-13 * peak) << "degree " << n << " k " << k;
    }
  }
}

TEST(Spherical, AsymmetricDistributionDiffersFromItsAverage) {
  // Not a tautology check: a distribution with m ≠ 0 terms gives coefficients that differ from
  // the zonal part's (so a renderer that dropped them would be caught), while c_0 averaged over
  // the circle's rotations about the axis is the zonal part's.
  std::vector<double> a(9, 0.0);
  a[0] = 1;
  a[SphericalHarmonics::index(2, 2)] = 0.5;
  const SphericalHarmonics d = SphericalHarmonics::from_coefficients(a);
  EXPECT_FALSE(d.is_zonal());
  CircleWorkspace ws;
  std::vector<cplx> c;
  // Circle through the axis in the C = 0 plane: 1 + (√3/4) sin²θ cos 0 → c_0 = 1 + √3/8.
  haze::airlight::circle_coefficients(d, {0, 0, 1}, {1, 0, 0}, c, ws);
  EXPECT_NEAR(c[0].real(), 1 + std::sqrt(3.0) / 8, 1e-15);
  haze::airlight::circle_coefficients(d, {0, 0, 1}, {0, 1, 0}, c, ws);  // C = 90: cos 2C = −1
  EXPECT_NEAR(c[0].real(), 1 - std::sqrt(3.0) / 8, 1e-15);
}

}  // namespace
