// Numerical segment methods (numerical.hpp) against closed-form: convergence as N grows on
// smooth cases, the expected rates (Gauss spectral, midpoint ~1/N², Monte Carlo within a few
// standard errors), finiteness on degenerate inputs, the factory's name parsing, and a small
// in-process version of `haze study` on the mpmath stress table (stable properties only, no
// timings).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/gauss_legendre.hpp"
#include "haze/methods/registry.hpp"
#include "haze/methods/numerical.hpp"

namespace {

namespace al = haze::airlight;
constexpr double inf = std::numeric_limits<double>::infinity();

struct Case {
  al::RayLightGeometry g;
  al::CosinePolynomial phase, dist;
  double sigma_t, t0, t1;
};

// A smooth case: the light 1 unit off the ray, segment of a few units, Rayleigh phase and a
// cos^4 spot.
Case smooth(double t1 = 6.0) {
  return {al::ray_light_geometry({0, 0, 0}, {0, 0, 1}, {1, 0.2, 2}, haze::normalized(haze::Vec3{0.3, 0, 1})),
          al::phase::rayleigh(), al::distribution::spot(4), 0.3, 0.5, t1};
}

double eval(const std::string& name, const Case& c) {
  auto m = haze::methods::make_method(name);
  m->prepare(c.g, c.phase, c.dist);
  return m->evaluate(c.sigma_t, c.t0, c.t1);
}

double rel_err(const std::string& name, const Case& c) {
  const double ref = eval("closed-form", c);
  return std::abs(eval(name, c) - ref) / std::abs(ref);
}

TEST(Numerical, GaussLegendreRuleIntegratesPolynomialsExactly) {
  std::vector<double> x, w;
  for (int n : {1, 2, 5, 16, 64, 257}) {
    al::gauss_legendre_rule(n, x, w);
    // Exact for degree ≤ 2n-1: ∫ x^k = 2/(k+1) for even k.
    for (int k = 0; k <= std::min(2 * n - 1, 40); k += 2) {
      double s = 0;
      for (int i = 0; i < n; ++i) s += w[i] * std::pow(x[i], k);
      EXPECT_NEAR(s, 2.0 / (k + 1), 1e-14) << "n " << n << " k " << k;
    }
  }
}

TEST(Numerical, GaussConvergesSpectrally) {
  for (const Case& c : {smooth(), smooth(inf)}) {
    double prev = inf;
    for (int n : {4, 8, 16, 32}) {
      const double e = rel_err("gauss:" + std::to_string(n), c);
      EXPECT_LT(e, prev) << "gauss:" << n;
      prev = std::max(e, 1e-15);
    }
    EXPECT_LT(rel_err("gauss:64", c), 1e-10);
  }
}

TEST(Numerical, MidpointRulesConvergeAsOneOverNSquared) {
  const Case c = smooth();
  for (const std::string m : {"raymarch", "raymarch-angle"}) {
    const double e1 = rel_err(m + ":128", c), e2 = rel_err(m + ":256", c), e3 = rel_err(m + ":512", c);
    EXPECT_GT(e1 / e2, 3.5) << m;
    EXPECT_LT(e1 / e2, 4.5) << m;
    EXPECT_GT(e2 / e3, 3.5) << m;
    EXPECT_LT(e2 / e3, 4.5) << m;
    EXPECT_LT(e3, 1e-4) << m;
  }
  // Infinite segment: ray marching to e^{-σt t} = 1e-17, then O(1/N²).
  const Case ci = smooth(inf);
  EXPECT_LT(rel_err("raymarch:4096", ci), 1e-4);
  EXPECT_LT(rel_err("raymarch-angle:4096", ci), 1e-6);
}

TEST(Numerical, MonteCarloWithinFiveStandardErrors) {
  for (const Case& c : {smooth(), smooth(inf)}) {
    const double ref = eval("closed-form", c);
    for (const std::string m : {"mc-equiangular", "mc-distance", "mc-mis"}) {
      double prev_se = inf;
      for (int n : {256, 4096, 65536}) {
        auto method = haze::methods::make_method(m + ":" + std::to_string(n));
        method->prepare(c.g, c.phase, c.dist);
        const double v = method->evaluate(c.sigma_t, c.t0, c.t1);
        const double se = dynamic_cast<haze::methods::MonteCarloMethod&>(*method).standard_error();
        EXPECT_GT(se, 0) << m << ":" << n;
        EXPECT_LE(std::abs(v - ref), 5 * se) << m << ":" << n;
        EXPECT_LT(se, 0.35 * prev_se) << m << ":" << n;  // ~1/√N: factor 1/4 per 16× samples
        prev_se = se;
      }
    }
  }
}

TEST(Numerical, MonteCarloIsReproducible) {
  const Case c = smooth();
  for (const std::string m : {"mc:64", "mc-distance:64", "mc-mis:64"}) EXPECT_EQ(eval(m, c), eval(m, c)) << m;
}

TEST(Numerical, DegenerateInputsAreFinite) {
  const std::vector<std::string> names = {"gauss:16", "raymarch:16", "raymarch-angle:16", "mc:16",
                                          "mc-distance:16", "mc-mis:16"};
  std::vector<Case> cases;
  Case c = smooth();
  c.t1 = c.t0;  // zero length
  cases.push_back(c);
  c = smooth(inf);
  c.sigma_t = 0;  // no extinction, infinite ray
  cases.push_back(c);
  c = smooth();
  c.sigma_t = 0;
  cases.push_back(c);
  c = smooth(inf);
  c.sigma_t = 500;  // optically thick: underflow
  cases.push_back(c);
  // The light on the ray's line (h at its floor), segment through it.
  c = {al::ray_light_geometry({0, 0, 0}, {0, 0, 1}, {0, 0, 2}, {1, 0, 0}), al::phase::rayleigh(),
       al::distribution::spot(4), 0.1, 0.0, inf};
  cases.push_back(c);
  // Light far behind the eye: θ near -π/2 at both ends.
  c = {al::ray_light_geometry({0, 0, 0}, {0, 0, 1}, {1e-6, 0, -50}, {0, 0, 1}), al::phase::rayleigh(),
       al::distribution::isotropic(), 0.1, 0.0, 3.0};
  cases.push_back(c);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    for (const auto& n : names) {
      const double v = eval(n, cases[i]);
      EXPECT_TRUE(std::isfinite(v)) << n << " case " << i;
      EXPECT_GE(v, 0) << n << " case " << i;
      if (i == 0) {
        EXPECT_EQ(v, 0) << n;
      }
    }
  }
  // No extinction, infinite ray, isotropic: A = (π/2 - θa)/h · Φ, exact for any rule in θ.
  Case z = smooth(inf);
  z.sigma_t = 0;
  z.phase = al::phase::isotropic();
  z.dist = al::distribution::isotropic();
  EXPECT_LT(rel_err("gauss:4", z), 1e-14);
  EXPECT_LT(rel_err("raymarch:4", z), 1e-14);  // falls back to the θ rule
  // Light behind the eye, close to the line: θ near -π/2, still accurate.
  EXPECT_LT(rel_err("gauss:32", cases.back()), 1e-10);
}

TEST(Numerical, FactoryParsesNamesAndRejectsBadCounts) {
  EXPECT_EQ(haze::methods::make_method("gauss:16")->name(), "gauss:16");
  EXPECT_EQ(haze::methods::make_method("mc:8")->name(), "mc-equiangular:8");
  EXPECT_EQ(haze::methods::make_method("raymarch-angle:3")->name(), "raymarch-angle:3");
  for (const char* bad : {"gauss:0", "gauss:-3", "gauss:", "gauss:12x", "gauss:1.5", "mc:abc",
                          "gauss:100000", "gauss", "simpson:8"})
    EXPECT_THROW(haze::methods::make_method(bad), std::invalid_argument) << bad;
  try {
    haze::methods::make_method("raymarch:0");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("raymarch:0"), std::string::npos) << e.what();
  }
}

// ---- A small study over the mpmath stress table (every 8th row) ----

struct Row {
  al::RayLightGeometry g;
  al::CosinePolynomial phase, dist;
  double sigma_s = 0, sigma_t = 0, intensity = 1, t0 = 0, t1 = inf, ref = 0, bound = 0;
  int order = 0;
  std::string id, case_name;
};

haze::Vec3 vec(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

al::CosinePolynomial polynomial(const nlohmann::json& j, bool is_phase) {
  if (j.is_string())
    return j.get<std::string>() == "rayleigh" ? al::phase::rayleigh()
           : is_phase                         ? al::phase::isotropic()
                                              : al::distribution::isotropic();
  if (j.contains("legendre")) {
    const auto c = j["legendre"].get<std::vector<double>>();
    return is_phase ? al::phase::legendre(c) : al::distribution::legendre(c);
  }
  return al::CosinePolynomial::from_power(j["power"].get<std::vector<double>>());
}

std::vector<Row> load_every(int k) {
  std::ifstream in(std::string(HAZE_TEST_DATA_DIR) + "/airlight/reference/segments.jsonl");
  std::vector<Row> out;
  std::string line;
  for (int i = 0; std::getline(in, line); ++i) {
    if (line.empty() || i % k != 0) continue;
    const auto q = nlohmann::json::parse(line);
    Row r;
    r.id = q.value("id", "");
    r.case_name = q.value("case", "");
    const auto& l = q["light"];
    const auto& m = q["medium"];
    const haze::Vec3 axis = l.contains("axis") ? haze::normalized(vec(l["axis"])) : haze::Vec3{0, 0, 1};
    r.g = al::ray_light_geometry(vec(q["eye"]), vec(q["dir"]), vec(l["position"]), axis);
    r.dist = l.contains("distribution") ? polynomial(l["distribution"], false) : al::distribution::isotropic();
    r.phase = m.contains("phase") ? polynomial(m["phase"], true) : al::phase::isotropic();
    r.intensity = l.value("intensity", 1.0);
    r.sigma_s = m["sigma_s"].get<double>();
    r.sigma_t = r.sigma_s + m.value("sigma_a", 0.0);
    if (q.contains("t0")) r.t0 = q["t0"].get<double>();
    if (q.contains("t1") && !q["t1"].is_string()) r.t1 = q["t1"].get<double>();
    r.ref = q["L_ref"].get<double>();
    r.bound = q["B"].get<double>();
    r.order = r.phase.order() + r.dist.order();
    out.push_back(std::move(r));
  }
  return out;
}

double mixed_error(al::SegmentMethod& m, const Row& r) {
  m.prepare(r.g, r.phase, r.dist);
  const double L = r.sigma_s * r.intensity * m.evaluate(r.sigma_t, r.t0, r.t1);
  if (L == r.ref) return 0;
  return std::isfinite(L) ? std::abs(L - r.ref) / (std::abs(r.ref) + 1e-3 * r.bound) : inf;
}

// Smooth rows: a finite segment not much longer than the light's distance, moderate H and order.
bool smooth_row(const Row& r) {
  const double len = r.t1 - r.t0, H = r.sigma_t * r.g.h;
  return std::isfinite(len) && len > 0 && r.g.h / len > 0.05 && H > 1e-4 && H < 5 && r.order <= 12 &&
         r.bound > 0;
}

struct ErrorStats {
  double median = 0, worst = 0;
};

ErrorStats stats(const std::string& name, const std::vector<Row>& rows) {
  auto m = haze::methods::make_method(name);
  std::vector<double> e;
  for (const auto& r : rows) e.push_back(mixed_error(*m, r));
  std::sort(e.begin(), e.end());
  return {e[e.size() / 2], e.back()};
}

TEST(NumericalStudy, ClosedFormBelowItsBoundAndNumericalErrorsFallWithN) {
  const auto rows = load_every(8);
  ASSERT_GT(rows.size(), 100u) << "reference table missing or truncated";
  {
    auto cf = haze::methods::make_method("closed-form");
    for (const auto& r : rows) EXPECT_LE(mixed_error(*cf, r), r.order <= 12 ? 1e-12 : 1e-10) << r.id;
  }
  std::vector<Row> smooth;
  std::copy_if(rows.begin(), rows.end(), std::back_inserter(smooth), smooth_row);
  ASSERT_GT(smooth.size(), 15u);
  // Deterministic rules: both median and worst error fall as N grows.
  for (const auto& [family, ns] : std::vector<std::pair<std::string, std::vector<int>>>{
           {"gauss", {4, 8, 16}}, {"raymarch", {16, 64, 256}}, {"raymarch-angle", {16, 64, 256}}}) {
    ErrorStats prev{inf, inf};
    for (int n : ns) {
      const std::string name = family + ":" + std::to_string(n);
      const ErrorStats s = stats(name, smooth);
      EXPECT_LT(s.median, prev.median) << name;
      EXPECT_LT(s.worst, prev.worst) << name;
      prev = {std::max(s.median, 1e-15), std::max(s.worst, 1e-15)};
    }
  }
  EXPECT_LT(stats("gauss:32", smooth).worst, 1e-10);
  // Monte Carlo: 64× the samples, median error down by well over 3 (1/√N predicts 8).
  for (const std::string family : {"mc-equiangular", "mc-distance", "mc-mis"}) {
    const double e64 = stats(family + ":64", smooth).median, e4096 = stats(family + ":4096", smooth).median;
    EXPECT_LT(e4096, e64 / 3) << family;
  }
  // Pegoraro et al. 2009's Taylor form: its error is the truncation of Φ·D's series, so the
  // seed paper's 6 terms beat its 4 on smooth rows, but it stays an approximation (and more
  // terms stop helping: the middle series has radius 1 and is evaluated out to |u| = 1; on
  // these rows taylor:8's median equals taylor:6's, 8e-3).
  const ErrorStats t4 = stats("taylor:4", smooth), t6 = stats("taylor:6", smooth);
  EXPECT_LT(t6.median, t4.median);
  EXPECT_GT(t6.median, 1e-6);
}

// The two published competitors on the rows they model (all rows of the table, for enough
// isotropic ones): sun2005 only isotropic phase and light, taylor:K everything.
TEST(NumericalStudy, PublishedCompetitorsErrorsAreTheirOwn) {
  const auto rows = load_every(1);
  ASSERT_GT(rows.size(), 1000u) << "reference table missing or truncated";
  std::vector<Row> iso, in_table, extrapolated;
  auto sun = haze::methods::make_method("sun2005");
  for (const auto& r : rows) {
    const bool supported = sun->unsupported(r.phase, r.dist).empty();
    EXPECT_EQ(supported, r.phase.order() == 0 && r.dist.order() == 0) << r.id;
    if (!supported) continue;
    iso.push_back(r);
    // Inside the table (H ≤ 10) and the light not behind the eye (x_h ≥ 0: otherwise the
    // prefactor e^{-σt x_h} of Sun et al.'s A0 multiplies the table's absolute error).
    const double H = r.sigma_t * r.g.h;
    if (H <= 10 && r.g.x_h >= 0) in_table.push_back(r);
    if (H > 10) extrapolated.push_back(r);
  }
  ASSERT_GE(in_table.size(), 10u);
  ASSERT_GE(extrapolated.size(), 2u);
  // Bilinear interpolation error: falls with the table size (O(1/n²) for smooth F).
  const ErrorStats s128 = stats("sun2005:128", in_table), s512 = stats("sun2005", in_table),
                   s1024 = stats("sun2005:1024", in_table);
  EXPECT_LT(s512.median, s128.median);
  EXPECT_LT(s1024.median, s512.median);
  EXPECT_LT(s512.median, 1e-3);  // the study: 3.6e-5 over the 15 such rows
  EXPECT_GT(s512.median, 1e-8);  // a table, not a closed form
  // Beyond the table (H > 10, linear extrapolation in u) it fails, as the seed paper reports.
  EXPECT_GT(stats("sun2005", extrapolated).worst, 1e-3);
  // With Φ·D constant the Taylor series is exact and taylor:K is a closed form: only the
  // integration is left, exact to rounding.
  for (const char* name : {"taylor:4", "taylor:6"}) {
    auto m = haze::methods::make_method(name);
    for (const auto& r : iso) EXPECT_LE(mixed_error(*m, r), 1e-12) << name << " " << r.id;
  }
}

}  // namespace
