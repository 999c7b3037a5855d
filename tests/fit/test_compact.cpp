// The compact (piecewise) fit form: the change of variable against hand-computed coefficients,
// a compact profile recovered on its piece with fewer terms than the full-range series, flux
// and positivity, and the round trip of the file through haze airlight.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>

#include "haze/airlight/gauss_legendre.hpp"
#include "haze/fit/distribution_file.hpp"
#include "haze/fit/fit.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/symmetric.hpp"

namespace {

using namespace haze::fit;
constexpr double pi = std::numbers::pi;
const std::string data_dir = std::string(HAZE_TEST_DATA_DIR) + "/fit/data/";

// The test profile: I(θ) = 1000·(4 cos θ − 2)³ cd for θ < 60°, 0 from 60° on, every degree.
// On the piece [cos 60°, 1] = [0.5, 1] the variable is t = 4x − 3 and I = 1000·(1 + t)³, with
// (1 + t)³ = 1 + 3t + 3t² + t³ = 2 P_0 + 3.6 P_1 + 2 P_2 + 0.4 P_3 (t² = (2P_2 + P_0)/3,
// t³ = (2P_3 + 3P_1)/5), and in x, 64 (x − 1/2)³ = −40 P_0 + 86.4 P_1 − 64 P_2 + 25.6 P_3.
const double mapped_ratio[] = {1.0, 1.8, 1.0, 0.2};         // m_n / m_0
const double x_ratio[] = {-20.0, 43.2, -32.0, 12.8};        // c_n / m_0

std::string cubic_csv() {
  std::ostringstream os;
  os.precision(17);
  os << "angle,cd\n";
  for (int k = 0; k <= 180; ++k) {
    const double x = std::cos(k * pi / 180);
    os << k << "," << (k < 60 ? 1000 * std::pow(4 * x - 2, 3) : 0.0) << "\n";
  }
  return os.str();
}

SymmetricProfile cubic_profile() { return azimuthal_average(parse_csv_profile(cubic_csv(), "cubic.csv")); }

TEST(Compact, ChangeOfVariableMatchesHandComputedCoefficients) {
  const std::vector<double> c = legendre_change_of_variable({2.0, 3.6, 2.0, 0.4}, 0.5, 1.0);
  const double expected[] = {-40.0, 86.4, -64.0, 25.6};
  ASSERT_EQ(c.size(), 4u);
  for (int n = 0; n < 4; ++n) EXPECT_NEAR(c[n], expected[n], 1e-12) << n;
  // The identity map [−1, 1] leaves the coefficients alone.
  const std::vector<double> same = legendre_change_of_variable({0.3, -0.2, 0.7, 0.1, 0.05}, -1.0, 1.0);
  const double m[] = {0.3, -0.2, 0.7, 0.1, 0.05};
  for (int n = 0; n < 5; ++n) EXPECT_NEAR(same[n], m[n], 1e-15) << n;
}

TEST(Compact, CutoffFromTheDataAndThePolynomialRecovered) {
  FitOptions o;
  o.tolerance = 1e-6;
  CompactOptions c;
  c.cutoff_fraction = 0;  // cut where the data is exactly zero
  const FitResult r = fit_compact(cubic_profile(), o, c);
  ASSERT_TRUE(r.compact);
  EXPECT_TRUE(r.met_tolerance);
  // The last non-zero value is at 59°, so the piece ends at the first zero node, 60°.
  EXPECT_NEAR(r.piece_from, 0.5, 1e-15);
  EXPECT_EQ(r.piece_to, 1.0);
  EXPECT_EQ(r.order, 3);
  ASSERT_EQ(r.legendre_mapped.size(), 4u);
  // m_0 is fixed by the table's integral, which the solid-angle rule computes with an error
  // from the kink at 60° (the function is not one polynomial on the sphere): measured 3e-7.
  for (int n = 0; n < 4; ++n) {
    EXPECT_NEAR(r.legendre_mapped[n] / r.legendre_mapped[0], mapped_ratio[n], 1e-6) << n;
    EXPECT_NEAR(r.legendre[n] / r.legendre_mapped[0], x_ratio[n], 1e-5) << n;
  }
  EXPECT_LT(r.rms_error, 1e-6);
  EXPECT_LT(std::fabs(r.flux_error), 1e-13);
  EXPECT_LT(r.conversion_error, 1e-13);
  // Zero outside the piece, the data's polynomial inside it.
  EXPECT_EQ(evaluate_fit(r, 0.4999), 0.0);
  EXPECT_EQ(evaluate_fit(r, -1.0), 0.0);
  EXPECT_NEAR(evaluate_fit(r, 1.0) / 8000.0, 1.0, 1e-6);
  EXPECT_NEAR(evaluate_fit(r, std::cos(30 * pi / 180)) / (1000 * std::pow(4 * std::cos(30 * pi / 180) - 2, 3)), 1.0,
              1e-6);
}

TEST(Compact, FewerTermsThanTheFullRangeSeries) {
  const SymmetricProfile p = cubic_profile();
  const FitOptions o;  // 1% of the peak
  const FitResult full = fit_legendre(p, o), compact = fit_compact(p, o);
  ASSERT_TRUE(full.met_tolerance);
  ASSERT_TRUE(compact.met_tolerance);
  EXPECT_LE(compact.order, 3);
  EXPECT_GT(full.order, compact.order + 3) << full.order;
}

TEST(Compact, NonNegativeOnThePieceAndFluxPreservedOnRealData) {
  const SymmetricProfile p = azimuthal_average(read_profile(data_dir + "roadway_TypeII_AEL_ASA15M_bilateral.ies"));
  for (int order : {-1, 6, 20}) {
    FitOptions o;
    o.order = order;
    const FitResult r = fit_compact(p, o);
    ASSERT_TRUE(r.compact);
    EXPECT_EQ(r.piece_from, 0.0);  // the file stops at 90°
    if (order == 20) {
      // On the half sphere P_20(t) continued to x = −1 is 5.8^20 ≈ 2e15: the x series is
      // rounding, and the conversion limit rejects it.
      EXPECT_GT(r.conversion_error, 1e-6);
      EXPECT_FALSE(r.met_tolerance);
      continue;
    }
    EXPECT_LT(r.conversion_error, 1e-8) << order;
    if (order < 0) {
      EXPECT_TRUE(r.met_tolerance);
    }
    // Flux: the fitted function integrated over the sphere, by an independent rule (midpoint
    // sums in θ on the piece), against the table's own integral; positivity on the same points.
    // Both within the rounding the change of variable costs (10 × conversion_error).
    const double a = std::acos(r.piece_to), b = std::acos(r.piece_from);
    double flux = 0, lowest = 1e300;
    const int k_max = 200000;
    for (int k = 0; k < k_max; ++k) {
      const double th = a + (b - a) * (k + 0.5) / k_max;
      const double v = evaluate_fit(r, std::cos(th));
      flux += v * std::sin(th) * (b - a) / k_max;
      lowest = std::min(lowest, v);
    }
    flux *= 2 * pi;
    const double rounding = 10 * r.conversion_error + 1e-12;
    EXPECT_NEAR(flux / r.data_integral, 1.0, rounding + 1e-9) << order;  // + the midpoint rule's error
    EXPECT_GE(lowest / r.peak, -rounding) << order;
    EXPECT_LT(std::fabs(r.flux_error), rounding) << order;
  }
}

TEST(Compact, ConversionLimitIsEnforced) {
  CompactOptions c;
  c.max_conversion_error = 1e-300;  // nothing passes
  const FitResult r = fit_compact(cubic_profile(), FitOptions{}, c);
  EXPECT_FALSE(r.met_tolerance);
}

// ---- The file through haze fit and haze airlight -------------------------------------------

std::string temp_dir() {
  static std::string dir = [] {
    std::string t = ::testing::TempDir() + "haze_compact_XXXXXX";
    return std::string(mkdtemp(t.data()));
  }();
  return dir;
}

std::string run(const std::string& command, int* status) {
  FILE* p = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int s = pclose(p);
  *status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  return out;
}

// P_n series, a plain three-term recurrence (independent of the fitter's Clenshaw).
double legendre_sum(const std::vector<double>& c, double x) {
  double p0 = 1, p1 = x, s = c[0];
  for (std::size_t n = 1; n < c.size(); ++n) {
    s += c[n] * p1;
    const double p2 = ((2.0 * n + 1) * x * p1 - n * p0) / (n + 1.0);
    p0 = p1;
    p1 = p2;
  }
  return s;
}

TEST(CompactCli, FileRoundTripsThroughHazeAirlight) {
  const std::string out = temp_dir() + "/road_compact.json";
  int status = 0;
  const std::string line = run(std::string(HAZE_BINARY) + " fit " + data_dir +
                                   "roadway_TypeII_AEL_ASA15M_bilateral.ies --form compact -o " + out + " 2>/dev/null",
                               &status);
  ASSERT_EQ(status, 0) << line;
  EXPECT_NE(line.find("compact on gamma 0-90 deg"), std::string::npos) << line;
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("form"), "compact");
  const nlohmann::json& piece = j.at("pieces").at(0);
  const double from = piece.at("from"), to = piece.at("to");
  const std::vector<double> c = piece.at("legendre").get<std::vector<double>>();
  const double intensity = j.at("intensity").at("watt_per_sr");
  // The x series carries the change of variable's rounding (order 13 on the half sphere:
  // measured 1.7e-9 of the peak); two evaluations of it agree to about that.
  const double conversion = j.at("fit").at("conversion_error");
  ASSERT_LT(conversion, 1e-8);
  const double rounding = 10 * conversion * j.at("intensity").at("peak_candela").get<double>() /
                          j.at("intensity").at("candela").get<double>();

  // read back by the fitter's own reader: the same function
  const DistributionFile d = read_distribution_file(out);
  ASSERT_EQ(d.pieces.size(), 1u);
  const haze::airlight::PiecewiseCosine D = to_piecewise_cosine(d);
  for (double x : {-0.9, -0.01, 0.0, 0.3, 0.77, 1.0})
    EXPECT_NEAR(D(x), x < from || x > to ? 0.0 : legendre_sum(c, x), rounding) << x;

  // haze airlight with the file's pieces, a ray below the light (ς = 2/d > 0 all along) and one
  // above it (ς < 0: no light).
  const std::string queries = temp_dir() + "/q.jsonl";
  {
    std::ofstream q(queries);
    for (double z : {-2.0, 2.0}) {
      nlohmann::json query = {{"eye", {-5.0, 0.5, z}},
                              {"dir", {1.0, 0.0, 0.0}},
                              {"t0", 0.0},
                              {"t1", 10.0},
                              {"light",
                               {{"position", {0.0, 0.0, 0.0}},
                                {"axis", {0.0, 0.0, -1.0}},
                                {"intensity", intensity},
                                {"distribution", {{"pieces", j.at("pieces")}}}}},
                              {"medium", {{"sigma_s", 0.1}, {"sigma_a", 0.02}}}};
      q << query.dump() << "\n";
    }
  }
  std::istringstream results(run(std::string(HAZE_BINARY) + " airlight < " + queries, &status));
  ASSERT_EQ(status, 0);
  std::string below, above;
  std::getline(results, below);
  std::getline(results, above);
  const double l_below = nlohmann::json::parse(below).at("L"), l_above = nlohmann::json::parse(above).at("L");

  // Reference: composite 20-point Gauss–Legendre on 200 sub-intervals of the smooth integrand
  // e^{-σt t} σs (1/4π) I D(ς) e^{-σt d} / d², D from the file's coefficients.
  std::vector<double> gx, gw;
  haze::airlight::gauss_legendre_rule(20, gx, gw);
  const double sigma_s = 0.1, sigma_t = 0.12;
  double ref = 0;
  for (int i = 0; i < 200; ++i) {
    const double a = 10.0 * i / 200, b = 10.0 * (i + 1) / 200;
    for (int k = 0; k < 20; ++k) {
      const double t = 0.5 * (a + b) + 0.5 * (b - a) * gx[k];
      const double px = -5 + t, py = 0.5, pz = -2.0;
      const double dist = std::sqrt(px * px + py * py + pz * pz);
      const double s = -pz / dist;  // axis (0, 0, -1)
      ref += 0.5 * (b - a) * gw[k] * std::exp(-sigma_t * t) * sigma_s / (4 * pi) * intensity *
             legendre_sum(c, s) * std::exp(-sigma_t * dist) / (dist * dist);
    }
  }
  ASSERT_GT(ref, 0);
  EXPECT_NEAR(l_below / ref, 1.0, rounding + 1e-12);
  EXPECT_EQ(l_above, 0.0);
}

TEST(CompactCli, AutoWritesTheFormWithFewerTermsAndRecordsTheOther) {
  const std::string csv = temp_dir() + "/cubic.csv", out = temp_dir() + "/cubic.json";
  {
    std::ofstream f(csv);
    f << cubic_csv();
  }
  int status = 0;
  const std::string png = temp_dir() + "/cubic.png";
  const std::string line = run(
      std::string(HAZE_BINARY) + " fit " + csv + " --form auto --cutoff-fraction 0 --plot " + png + " -o " + out, &status);
  ASSERT_EQ(status, 0);
  {
    std::ifstream p(png, std::ios::binary);
    std::string head(4, '\0');
    p.read(head.data(), 4);
    EXPECT_EQ(head.substr(1, 3), "PNG");
  }
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << line;
  EXPECT_NE(line.find("compact on gamma 0-60 deg, order "), std::string::npos) << line;
  EXPECT_NE(line.find(" (legendre needs order "), std::string::npos) << line;
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("form"), "compact");
  EXPECT_EQ(j.at("alternative").at("form"), "legendre");
  EXPECT_GT(j.at("alternative").at("order").get<int>(), j.at("order").get<int>());
  // A phase table is fitted in the legendre form only: a usage error.
  const std::string table = temp_dir() + "/iso.csv";
  {
    std::ofstream t(table);
    t << "mu,p\n-1,0.1\n0,0.1\n1,0.1\n";
  }
  run(std::string(HAZE_BINARY) + " fit --phase " + table + " --form compact -o " + temp_dir() + "/p.json 2>/dev/null",
      &status);
  EXPECT_EQ(status, 2);
}

// The compact file named by a scene: rendered (haze render), it gives the same image as the
// full-range fit of the same profile within the two fits' own differences (both within 1% RMS
// of the data), while an isotropic light of the same intensity (the same flux) is far off: the
// pieces are read and used.
TEST(CompactCli, SceneRendersTheCompactFile) {
  int status = 0;
  const std::string dir = temp_dir(), profile = data_dir + "roadway_TypeII_AEL_ASA15M_bilateral.ies";
  run(std::string(HAZE_BINARY) + " fit " + profile + " --form compact -o " + dir + "/rc.json 2>/dev/null", &status);
  ASSERT_EQ(status, 0);
  run(std::string(HAZE_BINARY) + " fit " + profile + " -o " + dir + "/rl.json 2>/dev/null", &status);
  ASSERT_EQ(status, 0);
  std::ifstream in(dir + "/rc.json");
  const double watt_per_sr = nlohmann::json::parse(in).at("intensity").at("watt_per_sr");
  auto render = [&](const std::string& name, const std::string& light) {
    {
      std::ofstream f(dir + "/" + name + ".toml");
      f.precision(17);
      f << "[camera]\nposition = [0, 0, 12]\nlook_at = [0, 0, 0]\nup = [0, 1, 0]\nvfov = 60\nresolution = [64, 48]\n"
           "[medium]\nsigma_s = 0.1\nsigma_a = 0.01\n[[light]]\nposition = [0, 0, 0]\naxis = [0, -1, 0]\n"
        << light << "\n";
    }
    run(std::string(HAZE_BINARY) + " render " + dir + "/" + name + ".toml -q -o " + dir + "/" + name + ".exr 2>&1",
        &status);
    EXPECT_EQ(status, 0) << name;
  };
  render("compact", "distribution = {file = \"rc.json\"}");
  render("legendre", "distribution = {file = \"rl.json\"}");
  std::ostringstream iso;
  iso.precision(17);
  iso << "intensity = " << watt_per_sr;
  render("isotropic", iso.str());
  auto mean_error = [&](const std::string& a, const std::string& b) {
    const std::string out = run(std::string(HAZE_BINARY) + " compare " + dir + "/" + a + ".exr " + dir + "/" + b +
                                    ".exr -o " + dir + "/e.png",
                                &status);
    EXPECT_EQ(status, 0);
    const std::size_t at = out.find("  mean ");  // "  mean 0.01158  max ..."
    return at == std::string::npos ? -1.0 : std::stod(out.substr(at + 7));
  };
  const double compact = mean_error("compact", "legendre");
  EXPECT_GE(compact, 0.0);
  EXPECT_LT(compact, 0.03);                             // measured 0.0116
  EXPECT_GT(mean_error("isotropic", "legendre"), 0.5);  // measured 1.25
}

}  // namespace
