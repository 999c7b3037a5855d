// The Ceres Legendre fit: known coefficients recovered, flux preserved, D ≥ 0 on a fine grid,
// the smallest order chosen, robust loss, phase tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "haze/fit/fit.hpp"
#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/symmetric.hpp"

namespace {

using namespace haze::fit;

const std::string data_dir = std::string(HAZE_TEST_DATA_DIR) + "/fit/data/";
const std::vector<double> known_b = {1.0, 1.2, 0.9, 0.55, 0.25, 0.08, 0.02};  // make_profiles.py
constexpr double pi = std::numbers::pi;

SymmetricProfile load(const std::string& file) { return azimuthal_average(read_profile(data_dir + file)); }

// min over a grid of 100001 points uniform in θ of the fit, relative to its peak value.
double fine_grid_min(const FitResult& r) {
  double lo = 1e300;
  for (int k = 0; k <= 100000; ++k) lo = std::min(lo, legendre_series(r.legendre, std::cos(pi * k / 100000)));
  return lo * r.scale / r.peak;
}

TEST(Fit, KnownLegendreCoefficientsAreRecovered) {
  FitOptions o;
  o.order = 6;
  const FitResult r = fit_legendre(load("profile_rotational.csv"), o);
  ASSERT_EQ(r.legendre.size(), known_b.size());
  for (std::size_t n = 0; n < known_b.size(); ++n) EXPECT_NEAR(r.legendre[n], known_b[n], 1e-9) << n;
  EXPECT_NEAR(r.scale / 500.0, 1.0, 1e-9);  // I = I0 since b_0 = 1
  EXPECT_LT(std::fabs(r.flux_error), 1e-12);
  EXPECT_LT(r.rms_error, 1e-12);
  EXPECT_STREQ(r.weight_rule.c_str(), "Clenshaw-Curtis");
}

TEST(Fit, OrderSelectionFindsTheTrueOrderAtATightTolerance) {
  FitOptions o;
  o.tolerance = 1e-10;
  const FitResult r = fit_legendre(load("profile_rotational.csv"), o);
  EXPECT_EQ(r.order, 6);
  EXPECT_TRUE(r.met_tolerance);
  for (std::size_t n = 0; n < known_b.size(); ++n) EXPECT_NEAR(r.legendre[n], known_b[n], 1e-9) << n;
}

TEST(Fit, EveryVersionAndSymmetryFitsTheSameDistribution) {
  FitOptions o;
  o.order = 6;
  for (const char* f : {"ies_1986_rotational.ies", "ies_1991_quadrant.ies", "ies_1995_bilateral90.ies",
                        "ies_2002_bilateral0_crlf.ies", "ies_2019_full360.ies", "ies_2002_wrap345.ies", "ldt_isym0.ldt",
                        "ldt_isym1.ldt", "ldt_isym2.ldt", "ldt_isym3.ldt", "ldt_isym4.ldt", "profile_rotational.csv"}) {
    const FitResult r = fit_legendre(load(f), o);
    for (std::size_t n = 0; n < known_b.size(); ++n) EXPECT_NEAR(r.legendre[n], known_b[n], 1e-9) << f << " n=" << n;
    EXPECT_NEAR(r.scale / 500.0, 1.0, 1e-9) << f;
  }
}

TEST(Fit, SmallestOrderMeetingTheTolerance) {
  const SymmetricProfile p = load("spot_lower_hemisphere.ies");
  FitOptions o;
  const FitResult r = fit_legendre(p, o);
  ASSERT_TRUE(r.met_tolerance);
  EXPECT_LE(r.rms_error, o.tolerance);
  FitOptions below = o;
  below.order = r.order - 1;
  const FitResult q = fit_legendre(p, below);
  EXPECT_TRUE(q.rms_error > o.tolerance || q.min_before_lift < -o.min_tolerance) << q.rms_error;
}

TEST(Fit, NonNegativeOnAFineGridWithFluxPreserved) {
  for (const char* f : {"spot_lower_hemisphere.ies", "roadway_TypeII_AEL_ASA15M_bilateral.ies"}) {
    for (int order : {-1, 12, 40}) {
      FitOptions o;
      o.order = order;
      const FitResult r = fit_legendre(load(f), o);
      EXPECT_GE(fine_grid_min(r), -1e-12) << f << " order " << r.order;
      EXPECT_GE(r.min_over_peak, 0.0) << f;
      EXPECT_GE(r.min_before_lift, -1e-3) << f;
      EXPECT_LT(std::fabs(r.flux_error), 1e-12) << f;
      EXPECT_DOUBLE_EQ(r.legendre[0], 1.0);
    }
  }
}

TEST(Fit, PenaltyLeavesOnlyATinyDipThatTheLiftRemoves) {
  // On the spot at order 20 the penalised fit still dips below zero between penalty points (the
  // constraint is active), by less than 1e-6 of the peak; the lift makes it ≥ 0.
  const SymmetricProfile p = load("spot_lower_hemisphere.ies");
  FitOptions o;
  o.order = 20;
  const FitResult r = fit_legendre(p, o);
  EXPECT_GE(fine_grid_min(r), -1e-12);
  EXPECT_LT(r.min_before_lift, 0.0);  // before the final lift, the penalty leaves only a tiny dip
  EXPECT_GT(r.min_before_lift, -1e-6);
}

TEST(Fit, RobustLossResistsOutliers) {
  SymmetricProfile p = load("profile_rotational.csv");
  const double peak = *std::max_element(p.value.begin(), p.value.end());
  for (std::size_t j : {10u, 30u, 50u}) p.value[j] += 0.3 * peak;
  FitOptions plain;
  plain.order = 6;
  FitOptions robust = plain;
  robust.robust = true;
  const FitResult a = fit_legendre(p, plain), b = fit_legendre(p, robust);
  double ea = 0, eb = 0;
  // Compare the shapes S·Σ b_n P_n against the true 500·D on a grid.
  for (int k = 0; k <= 1000; ++k) {
    const double x = std::cos(pi * k / 1000);
    double truth = 0;
    for (std::size_t n = 0; n < known_b.size(); ++n) truth += known_b[n] * std::legendre(static_cast<unsigned>(n), x);
    ea = std::max(ea, std::fabs(a.scale * legendre_series(a.legendre, x) - 500 * truth) / peak);
    eb = std::max(eb, std::fabs(b.scale * legendre_series(b.legendre, x) - 500 * truth) / peak);
  }
  EXPECT_LT(eb, 0.5 * ea) << "plain " << ea << " robust " << eb;
  EXPECT_LT(std::fabs(b.flux_error), 1e-12);  // the flux is still that of the (outlier) table
}

std::string hg_table(double g, bool cosine_grid) {
  std::string t = cosine_grid ? "mu,p\n" : "theta_deg,p\n";
  char buf[64];
  for (int k = 0; k <= 2000; ++k) {
    const double mu = cosine_grid ? -1.0 + k / 1000.0 : std::cos(pi * k / 2000);
    const double v = (1 - g * g) / (4 * pi * std::pow(1 + g * g - 2 * g * mu, 1.5));
    std::snprintf(buf, sizeof buf, "%.12g,%.17g\n", cosine_grid ? mu : 180.0 * k / 2000, v);
    t += buf;
  }
  return t;
}

TEST(FitPhase, HenyeyGreensteinTableNormalisedAndAsymmetryKept) {
  for (bool cosine : {false, true}) {
    const SymmetricProfile p = parse_phase_table(hg_table(0.5, cosine), "hg.csv");
    FitOptions o;
    o.tolerance = 1e-4;
    const FitResult r = fit_legendre(p, o);
    EXPECT_TRUE(r.met_tolerance);
    EXPECT_EQ(r.legendre[0], 1.0);  // a_0 = 1: ∫ Φ dω = 1 for the fitted series
    EXPECT_NEAR(r.data_integral, 1.0, 1e-5);
    EXPECT_NEAR(r.legendre[1], 3 * 0.5, 2e-4) << cosine;  // a_1 = 3g
    EXPECT_NEAR(r.legendre[2], 5 * 0.25, 5e-4) << cosine;
    EXPECT_GE(r.min_over_peak, 0.0);
  }
}

TEST(FitPhase, MalformedTableMessages) {
  try {
    parse_phase_table("mu,p\n-1,1\n0.5,2\n", "t.csv");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "t.csv:3:1: error: expected last cosine 1 (the table must cover [-1, 1]) got '0.5'");
  }
  try {
    parse_phase_table("theta_deg,p\n0,1\n90,-2\n180,1\n", "t.csv");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "t.csv:3:4: error: expected phase value (number >= 0) got '-2'");
  }
}

}  // namespace
