// The study's published competitors (sun2005.hpp, taylor2009.hpp): Sun et al. 2005's F(u, v)
// table against 25-digit mpmath values (tests/airlight/data/sun2005_f.json, from
// make_sun2005_f.py beside it), its exact cases and its refusal of anisotropic inputs;
// Pegoraro et al. 2009's Taylor form integrating its own truncated series exactly, and its
// Taylor coefficients matching the function near each expansion point.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/gauss_legendre.hpp"
#include "haze/methods/registry.hpp"
#include "haze/methods/numerical.hpp"
#include "haze/methods/sun2005.hpp"
#include "haze/methods/taylor2009.hpp"

namespace {

namespace al = haze::airlight;
constexpr double inf = std::numeric_limits<double>::infinity();

nlohmann::json sun_reference() {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/airlight/data/sun2005_f.json");
  return nlohmann::json::parse(in);
}

TEST(Sun2005, TableNodesMatchMpmath) {
  const auto ref = sun_reference();
  ASSERT_EQ(ref["n"].get<int>(), 512);
  const auto table = haze::methods::Sun2005Table::shared(512);
  int nodes = 0;
  for (const auto& p : ref["points"]) {
    const double f = std::stod(p["F"].get<std::string>());
    const int i = p["i"].get<int>(), j = p["j"].get<int>();
    // The direct quadrature, at every point.
    EXPECT_NEAR(haze::methods::sun2005_f(p["u"].get<double>(), p["v"].get<double>()), f, 1e-14) << p.dump();
    if (i < 0) continue;
    ++nodes;
    EXPECT_NEAR(table->node(i, j), f, 2e-15) << p.dump();
    // A lookup at a node returns the node.
    EXPECT_NEAR(table->lookup(p["u"].get<double>(), p["v"].get<double>()), f, 4e-15) << p.dump();
  }
  EXPECT_GT(nodes, 50);
}

TEST(Sun2005, BilinearErrorFallsAsTheTableGrows) {
  // Off-node points inside the table: the interpolation error of an n × n table is O(1/n²).
  const auto ref = sun_reference();
  double prev = inf;
  for (int n : {64, 256, 1024}) {
    const auto table = haze::methods::Sun2005Table::shared(n);
    double worst = 0;
    for (const auto& p : ref["points"]) {
      if (p["i"].get<int>() >= 0) continue;
      const double f = std::stod(p["F"].get<std::string>());
      worst = std::max(worst, std::abs(table->lookup(p["u"].get<double>(), p["v"].get<double>()) - f));
    }
    EXPECT_LT(worst, prev / 8) << "n " << n;  // 1/n² predicts 16 per 4× size
    prev = worst;
  }
  EXPECT_LT(prev, 3e-5);
}

al::RayLightGeometry geometry() {
  return al::ray_light_geometry({0, 0, 0}, {0, 0, 1}, {1, 0.2, 2}, haze::normalized(haze::Vec3{0.3, 0, 1}));
}

TEST(Sun2005, ExactWithoutExtinctionAndCloseInsideTheTable) {
  const auto g = geometry();
  const auto phase = al::phase::isotropic();
  const auto light = al::distribution::isotropic();
  auto sun = haze::methods::make_method("sun2005");
  auto cf = haze::methods::make_method("closed-form");
  EXPECT_EQ(sun->name(), "sun2005");
  EXPECT_EQ(haze::methods::make_method("sun2005:64")->name(), "sun2005:64");
  sun->prepare(g, phase, light);
  cf->prepare(g, phase, light);
  for (auto [t0, t1] : {std::pair{0.0, 6.0}, std::pair{0.5, 1.5}, std::pair{3.0, inf}}) {
    // σt = 0: F(0, v) = v, which bilinear interpolation reproduces exactly.
    const double ref0 = cf->evaluate(0, t0, t1);
    EXPECT_NEAR(sun->evaluate(0, t0, t1), ref0, 1e-14 * ref0);
    // H ≤ 10: only the table's interpolation error (measured 1e-5 to 5e-3 relative here).
    for (double st : {0.03, 0.3, 3.0}) {
      const double ref = cf->evaluate(st, t0, t1);
      EXPECT_NEAR(sun->evaluate(st, t0, t1), ref, 1e-2 * ref) << st << " " << t0 << " " << t1;
    }
  }
}

TEST(Sun2005, RefusesAnisotropicInputs) {
  auto sun = haze::methods::make_method("sun2005");
  const auto g = geometry();
  EXPECT_TRUE(sun->unsupported(al::phase::isotropic(), al::distribution::isotropic()).empty());
  const std::string why = sun->unsupported(al::phase::rayleigh(), al::distribution::isotropic());
  EXPECT_EQ(why, "sun2005 (Sun et al. 2005) models an isotropic phase function and an isotropic light only "
                 "(got phase order 2, light order 0)");
  EXPECT_FALSE(sun->unsupported(al::phase::isotropic(), al::distribution::spot(4)).empty());
  try {
    sun->prepare(g, al::phase::rayleigh(), al::distribution::isotropic());
    FAIL() << "prepare accepted a Rayleigh phase";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), why);
  }
  // Every other method accepts everything.
  for (const char* name : {"closed-form", "gauss:8", "taylor:4"})
    EXPECT_TRUE(haze::methods::make_method(name)->unsupported(al::phase::rayleigh(), al::distribution::spot(4)).empty());
}

TEST(Taylor2009, ExactForConstantPhaseAndLightWithoutExtinction) {
  // Φ·D constant: the series is exact, so taylor:K is a closed form, also for σt = 0 on
  // infinite rays (the far region's moments in their H = 0 limits).
  const auto g = geometry();
  const auto phase = al::phase::isotropic();
  const auto light = al::distribution::isotropic();
  auto cf = haze::methods::make_method("closed-form");
  cf->prepare(g, phase, light);
  for (const char* name : {"taylor:1", "taylor:4", "taylor:6"}) {
    auto m = haze::methods::make_method(name);
    m->prepare(g, phase, light);
    for (double t0 : {0.0, 2.5, 3.5}) {
      const double ref = cf->evaluate(0, t0, inf);
      EXPECT_NEAR(m->evaluate(0, t0, inf), ref, 1e-13 * ref) << name << " " << t0;
    }
  }
}

TEST(Taylor2009, NamesAndCounts) {
  EXPECT_EQ(haze::methods::make_method("taylor:4")->name(), "taylor:4");
  EXPECT_EQ(haze::methods::make_method("taylor:6")->name(), "taylor:6");
  EXPECT_THROW(haze::methods::make_method("taylor:0"), std::invalid_argument);
  EXPECT_THROW(haze::methods::make_method("taylor:9"), std::invalid_argument);
  EXPECT_THROW(haze::methods::make_method("sun2005:1"), std::invalid_argument);
}

// Φ·D at light angle θ.
double angular(const al::CosinePolynomial& phase, const al::CosinePolynomial& light, const al::RayLightGeometry& g,
               double theta) {
  const double s = std::sin(theta), c = std::cos(theta);
  return phase(-s) * light(std::clamp(g.d_el * s + g.d_c * c, -1.0, 1.0));
}

TEST(Taylor2009, CoefficientsAreTheTaylorSeries) {
  const auto g = geometry();
  const auto phase = al::phase::rayleigh();
  const auto light = al::distribution::spot(4);
  // Near each expansion point the K-term series agrees to O(x^K).
  struct Region {
    haze::methods::Taylor2009Region region;
    double (*theta)(double);
  };
  const Region regions[] = {
      {haze::methods::Taylor2009Region::near_end, [](double v) { return 2 * std::atan(v) - M_PI / 2; }},
      {haze::methods::Taylor2009Region::middle, [](double u) { return std::atan(u); }},
      {haze::methods::Taylor2009Region::far_end, [](double w) { return M_PI / 2 - 2 * std::atan(w); }},
  };
  for (const auto& r : regions) {
    std::vector<double> c(6);
    haze::methods::taylor2009_coefficients(phase, light, g.d_el, g.d_c, r.region, c);
    for (double x : {1e-2, 2e-2}) {
      double series = 0, p = 1;
      for (double ck : c) {
        series += ck * p;
        p *= x;
      }
      // Remainder ~ c_6 x^6: far below 1e-9 at x = 0.02 for these smooth functions.
      EXPECT_NEAR(series, angular(phase, light, g, r.theta(x)), 1e-8) << static_cast<int>(r.region) << " " << x;
    }
  }
}

// ∫ e^{-σt(t + d)}/d² · (K-term series of Φ·D in the region's variable) dt over [t0, t1]: the
// reference for what taylor:K must return. The series changes at θ = ±π/4 (|u| = 1), so each
// region is integrated on its own, by a 200-node Gauss–Legendre rule in θ (smooth there).
double truncated_series_integral(const al::CosinePolynomial& phase, const al::CosinePolynomial& light,
                                 const al::RayLightGeometry& g, int k, double sigma_t, double t0, double t1) {
  static const auto rule = [] {
    std::pair<std::vector<double>, std::vector<double>> r;
    al::gauss_legendre_rule(200, r.first, r.second);
    return r;
  }();
  const double ta = std::atan((t0 - g.x_h) / g.h), tb = std::isinf(t1) ? M_PI / 2 : std::atan((t1 - g.x_h) / g.h);
  std::vector<double> c[3];
  for (int r = 0; r < 3; ++r) {
    c[r].resize(k);
    haze::methods::taylor2009_coefficients(phase, light, g.d_el, g.d_c, static_cast<haze::methods::Taylor2009Region>(r), c[r]);
  }
  const double edges[4] = {-M_PI / 2, -M_PI / 4, M_PI / 4, M_PI / 2};
  double total = 0;
  for (int r = 0; r < 3; ++r) {
    const double lo = std::max(ta, edges[r]), hi = std::min(tb, edges[r + 1]);
    if (!(hi > lo)) continue;
    double sum = 0;
    for (std::size_t i = 0; i < rule.first.size(); ++i) {
      const double th = 0.5 * (lo + hi) + 0.5 * (hi - lo) * rule.first[i];
      const double u = std::tan(th), v = u + std::hypot(1.0, u);
      const double var = r == 0 ? v : (r == 1 ? u : 1 / v);
      double series = 0, p = 1;
      for (double ck : c[r]) {
        series += ck * p;
        p *= var;
      }
      // e^{-σt(t + d)} dt/d² = e^{-σt x_h} e^{-H v} dθ/h.
      sum += rule.second[i] * std::exp(-sigma_t * g.x_h - sigma_t * g.h * v) / g.h * series;
    }
    total += 0.5 * (hi - lo) * sum;
  }
  return total;
}

TEST(Taylor2009, IntegratesItsOwnSeriesExactly) {
  // The method's whole error is its truncation: what it integrates, it integrates exactly,
  // on segments within one region and across all three, finite and infinite, with and
  // without extinction.
  const auto g = geometry();  // x_h = 2, h ≈ 1.02: regions split at t ≈ 0.98 and 3.02
  const auto phase = al::phase::rayleigh();
  const auto light = al::distribution::spot(4);
  for (int k : {1, 2, 4, 6, 8}) {
    // The w = 1/v recurrence K_k = 2 G_{-k} - K_{k-2} cancels by ~v² ≥ 5.8 per step: 1e-11 at K = 8.
    const double tol = k <= 6 ? 1e-12 : 1e-10;
    auto m = haze::methods::make_method("taylor:" + std::to_string(k));
    m->prepare(g, phase, light);
    for (double st : {0.0, 0.3, 3.0})
      for (auto [t0, t1] : {std::pair{0.0, 0.9}, std::pair{1.5, 2.5}, std::pair{3.5, 8.0}, std::pair{0.0, 6.0},
                            std::pair{2.0, 2.001}}) {
        const double ref = truncated_series_integral(phase, light, g, k, st, t0, t1);
        const double scale = al::segment_bound(g, st, t0, t1, phase.max_abs(), light.max_abs());
        EXPECT_NEAR(m->evaluate(st, t0, t1), ref, tol * scale) << k << " " << st << " " << t0 << " " << t1;
      }
    for (double st : {0.0, 0.3, 3.0}) {  // infinite rays
      const double ref = truncated_series_integral(phase, light, g, k, st, 3.5, inf);
      const double scale = al::segment_bound(g, st, 3.5, inf, phase.max_abs(), light.max_abs());
      EXPECT_NEAR(m->evaluate(st, 3.5, inf), ref, tol * scale) << k << " " << st;
    }
  }
}

}  // namespace
