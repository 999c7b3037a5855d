// The spherical (asymmetric) form: exact recovery of a known expansion from a type C grid, the
// type B and A conversions against the LM-63 geometry written out here, the file's spherical
// form read back, and `haze fit --form auto` choosing it.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "haze/fit/distribution_file.hpp"
#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/spherical_fit.hpp"

namespace {

using haze::Vec3;
using haze::airlight::SphericalHarmonics;
namespace hf = haze::fit;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

// A positive degree-4 distribution with terms in every kind of m (min ≥ 1 − Σ|a| = 0.15 > 0).
std::vector<double> known_coefficients() {
  std::vector<double> a(25, 0.0);
  a[SphericalHarmonics::index(0, 0)] = 1;
  a[SphericalHarmonics::index(1, 0)] = 0.3;
  a[SphericalHarmonics::index(1, 1)] = 0.25;
  a[SphericalHarmonics::index(2, -2)] = 0.15;
  a[SphericalHarmonics::index(3, 1)] = -0.1;
  a[SphericalHarmonics::index(4, 4)] = 0.05;
  return a;
}

// The known distribution on a type C grid: planes every 5°, γ every 2.5° over 0–180°, in cd.
hf::Photometry known_photometry(double candela) {
  const SphericalHarmonics d = SphericalHarmonics::from_coefficients(known_coefficients());
  hf::Photometry p;
  p.source_file = "known";
  p.format = "test";
  p.symmetry = hf::Symmetry::none;
  for (int i = 0; i < 72; ++i) p.c_deg.push_back(5.0 * i);
  for (int j = 0; j <= 72; ++j) p.gamma_deg.push_back(2.5 * j);
  for (double c : p.c_deg) {
    std::vector<double> plane;
    for (double g : p.gamma_deg) plane.push_back(candela * d.at_angles(g * kDeg, c * kDeg));
    p.intensity_cd.push_back(plane);
  }
  return p;
}

TEST(SphericalFit, RecoversAKnownExpansionExactly) {
  const hf::Photometry p = known_photometry(800);
  const hf::SphereGrid g = hf::sphere_grid(p);
  hf::FitOptions o;
  o.order = 4;
  const hf::SphericalFitResult r = hf::fit_spherical(g, o);
  ASSERT_EQ(r.degree, 4);
  const auto a = known_coefficients();
  // Mean intensity: 800 cd × a_00 (only Y_0^0 carries flux), and the shape itself.
  EXPECT_NEAR(r.scale, 800.0, 1e-9);
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(r.shape.coefficients()[k], a[k], 1e-11) << k;
  EXPECT_LE(r.rms_error, 1e-12);
  EXPECT_LE(std::abs(r.flux_error), 1e-13);
  EXPECT_GE(r.min_over_peak, 0.0);
}

TEST(SphericalFit, ChoosesTheSmallestDegreeThatMeetsTheTolerance) {
  hf::FitOptions o;
  o.tolerance = 1e-6;
  const hf::SphericalFitResult r = hf::fit_spherical(hf::sphere_grid(known_photometry(800)), o);
  EXPECT_EQ(r.degree, 4);
  EXPECT_TRUE(r.met_tolerance);
  // One degree less cannot meet it: the degree-4 term is 0.05 of a_00 (peak ~ 2).
  o.tolerance = 1e-6;
  o.order = 3;
  EXPECT_GT(hf::fit_spherical(hf::sphere_grid(known_photometry(800)), o).rms_error, 1e-3);
}

// Y_l^m(C, γ) from std::assoc_legendre (independent of airlight's recurrences).
double y_lm(int l, int m, double c, double gamma) {
  const int am = std::abs(m);
  const double norm =
      std::sqrt((am == 0 ? 1.0 : 2.0) * std::exp(std::lgamma(l - am + 1.0) - std::lgamma(l + am + 1.0)));
  const double s = norm * std::assoc_legendre(l, am, std::cos(gamma));
  return m >= 0 ? s * std::cos(m * c) : s * std::sin(am * c);
}

TEST(SphericalFit, UnevenPlanesMatchABruteForceLeastSquaresSolve) {
  // Planes at uneven C couple different m in the grid's sums (the solver groups them); the
  // result must be the weighted least-squares solution formed node by node, here by Gaussian
  // elimination in long double on the full normal equations (data far from zero, so the
  // non-negativity penalty stays inactive).
  hf::Photometry p;
  p.source_file = "uneven";
  p.symmetry = hf::Symmetry::none;
  p.c_deg = {0, 20, 50, 90, 130, 180, 200, 250, 290, 330};
  for (int j = 0; j <= 18; ++j) p.gamma_deg.push_back(10.0 * j);
  for (double c : p.c_deg) {
    std::vector<double> plane;
    for (double g : p.gamma_deg) {
      const double cr = c * kDeg, gr = g * kDeg;
      plane.push_back(100 * (2 + std::cos(gr) * (1 + 0.3 * std::sin(cr)) + 0.2 * std::cos(3 * cr) * std::pow(std::sin(gr), 2) +
                             0.5 * std::exp(-g / 30)));
    }
    p.intensity_cd.push_back(plane);
  }
  const hf::SphereGrid g = hf::sphere_grid(p);
  hf::FitOptions o;
  o.order = 3;
  const hf::SphericalFitResult r = hf::fit_spherical(g, o);
  ASSERT_GT(r.min_before_lift, 0.0);
  // Brute force: unknowns (l, m), 1 ≤ l ≤ 3; a_00 fixed to Σ w y / 4π.
  std::vector<std::pair<int, int>> lm;
  for (int l = 1; l <= 3; ++l)
    for (int m = -l; m <= l; ++m) lm.emplace_back(l, m);
  const std::size_t np = lm.size();
  std::vector<std::vector<long double>> a(np, std::vector<long double>(np + 1, 0.0L));
  long double flux = 0;
  for (std::size_t i = 0; i < g.c_deg.size(); ++i)
    for (std::size_t j = 0; j < g.gamma_deg.size(); ++j) flux += g.wc[i] * g.wg[j] * g.value[i][j];
  const long double a00 = flux / (4 * kPi);
  for (std::size_t i = 0; i < g.c_deg.size(); ++i)
    for (std::size_t j = 0; j < g.gamma_deg.size(); ++j) {
      const double c = g.c_deg[i] * kDeg, gm = g.gamma_deg[j] * kDeg, w = g.wc[i] * g.wg[j];
      std::vector<long double> row(np);
      for (std::size_t k = 0; k < np; ++k) row[k] = y_lm(lm[k].first, lm[k].second, c, gm);
      for (std::size_t k = 0; k < np; ++k) {
        for (std::size_t q = 0; q < np; ++q) a[k][q] += w * row[k] * row[q];
        a[k][np] += w * row[k] * (g.value[i][j] - a00);
      }
    }
  for (std::size_t k = 0; k < np; ++k)  // Gauss–Jordan with partial pivoting
  {
    std::size_t piv = k;
    for (std::size_t q = k + 1; q < np; ++q)
      if (std::fabs(a[q][k]) > std::fabs(a[piv][k])) piv = q;
    std::swap(a[k], a[piv]);
    for (std::size_t q = 0; q < np; ++q) {
      if (q == k) continue;
      const long double f = a[q][k] / a[k][k];
      for (std::size_t t = k; t <= np; ++t) a[q][t] -= f * a[k][t];
    }
  }
  EXPECT_NEAR(r.scale, static_cast<double>(a00), 1e-9 * r.scale);
  for (std::size_t k = 0; k < np; ++k) {
    const double want = static_cast<double>(a[k][np] / a[k][k]);
    const double got = r.scale * r.shape.coefficient(lm[k].first, lm[k].second);
    EXPECT_NEAR(got, want, 1e-9 * r.scale) << "l " << lm[k].first << " m " << lm[k].second;
  }
}

TEST(SphericalFit, ForcedDegreeAboveTheGridThrows) {
  hf::Photometry p = known_photometry(1);
  p.gamma_deg.resize(10);  // 0 .. 22.5°, filled with zeros to 180° at the same spacing
  for (auto& plane : p.intensity_cd) plane.resize(10);
  hf::FitOptions o;
  o.order = 65;
  EXPECT_THROW(hf::fit_spherical(hf::sphere_grid(p), o), std::invalid_argument);
}

// The LM-63 directions, written out from the definitions in profile.hpp: light frame
// x = H +90° (B) / lateral, y = V +90° (up), z = photometric axis.
Vec3 type_b_direction(double h, double v) {
  return {std::sin(h * kDeg), std::cos(h * kDeg) * std::sin(v * kDeg), std::cos(h * kDeg) * std::cos(v * kDeg)};
}
Vec3 type_a_direction(double h, double v) {
  return {std::cos(v * kDeg) * std::sin(h * kDeg), std::sin(v * kDeg), std::cos(v * kDeg) * std::cos(h * kDeg)};
}

// A floodlight-like function of direction, not symmetric about any plane of the frame, that goes
// to zero smoothly at 90° from the axis (the type B/A grids imply zero behind the luminaire).
double field(Vec3 d) { return 100 * d.z * d.z * (1.5 + 0.3 * d.x - 0.2 * d.y + 0.1 * d.x * d.y); }

std::string ies_ab(int type, const std::vector<double>& h, const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(17);
  s << "IESNA:LM-63-2002\n[TEST] synthetic type " << (type == 2 ? "B" : "A") << "\nTILT=NONE\n";
  s << "1 -1 1 " << v.size() << " " << h.size() << " " << type << " 2 0 0 0\n1 1 10\n";
  for (double x : v) s << x << " ";
  s << "\n";
  for (double x : h) s << x << " ";
  s << "\n";
  for (double hh : h) {
    for (double vv : v) s << field(type == 2 ? type_b_direction(hh, vv) : type_a_direction(hh, vv)) << " ";
    s << "\n";
  }
  return s.str();
}

std::vector<double> range(double a, double b, double step) {
  std::vector<double> out;
  for (double x = a; x <= b + 1e-9; x += step) out.push_back(x);
  return out;
}

TEST(SphericalFit, TypeBAndAGridsMapToTheLightFrame) {
  for (int type : {2, 3}) {
    const hf::Photometry p = hf::parse_ies(ies_ab(type, range(-90, 90, 10), range(-90, 90, 15)), "t.ies");
    const hf::PhotometricType t = type == 2 ? hf::PhotometricType::b : hf::PhotometricType::a;
    ASSERT_EQ(p.type, t);
    ASSERT_EQ(p.plane_measured.size(), p.c_deg.size());
    int measured = 0;
    for (std::size_t i = 0; i < p.c_deg.size(); ++i) {
      for (std::size_t j = 0; j < p.gamma_deg.size(); ++j) {
        const double want = p.plane_measured[i] ? field(hf::grid_direction(t, p.c_deg[i], p.gamma_deg[j])) : 0.0;
        EXPECT_NEAR(p.intensity_cd[i][j], want, 1e-9) << type << " C'=" << p.c_deg[i] << " g'=" << p.gamma_deg[j];
      }
      measured += p.plane_measured[i];
      // Unmeasured planes are behind the luminaire: their directions have z < 0.
      if (!p.plane_measured[i]) {
        EXPECT_LT(hf::grid_direction(t, p.c_deg[i], 90).z, 0) << p.c_deg[i];
      }
    }
    EXPECT_EQ(measured, type == 2 ? 13 : 19);  // V planes for B, H planes for A
  }
}

TEST(SphericalFit, TypeBLateralSymmetryIsMirrored) {
  const hf::Photometry half = hf::parse_ies(ies_ab(2, range(0, 90, 10), range(-90, 90, 15)), "t.ies");
  // H 0..90 mirrored: γ' = 90 − H runs 0..180 with 19 nodes, and the value at −H is the file's at H.
  ASSERT_EQ(half.gamma_deg.size(), 19u);
  for (std::size_t i = 0; i < half.c_deg.size(); ++i)
    for (std::size_t j = 0; j < half.gamma_deg.size(); ++j)
      EXPECT_EQ(half.intensity_cd[i][j], half.intensity_cd[i][half.gamma_deg.size() - 1 - j]);
}

TEST(SphericalFit, TypeBFitIsEvaluatedInTheLightFrame) {
  // The written expansion (light frame) at the file's own (H, V) directions, computed here from
  // the LM-63 geometry, gives the RMS error the fit reports, within the tolerance.
  const std::vector<double> h = range(-90, 90, 10), v = range(-90, 90, 15);
  const hf::Photometry p = hf::parse_ies(ies_ab(2, h, v), "t.ies");
  hf::FitOptions o;
  o.tolerance = 0.02;
  const hf::SphericalFitResult r = hf::fit_spherical(hf::sphere_grid(p), o);
  ASSERT_TRUE(r.met_tolerance);
  double peak = 0, sum = 0;
  int count = 0;
  for (double hh : h)
    for (double vv : v) peak = std::max(peak, field(type_b_direction(hh, vv)));
  for (double hh : h)
    for (double vv : v) {
      const Vec3 d = type_b_direction(hh, vv);
      const double e = (r.scale * r.shape(d) - field(d)) / peak;
      sum += e * e;
      ++count;
    }
  const double rms = std::sqrt(sum / count);
  EXPECT_NEAR(rms, r.rms_error, 1e-9 + 1e-6 * r.rms_error);
  EXPECT_LE(rms, 0.02);
  EXPECT_LE(std::abs(r.flux_error), 1e-12);
}

TEST(SphericalFit, EverySymmetryFormGivesTheSameFit) {
  // tests/fit/data holds one quadrant-symmetric luminaire in every IES LM-63 horizontal range
  // (0-90, 0-180, 90-270, 0-345 wrapping, 0-360 with the closing plane) and every EULUMDAT Isym
  // (0, 2, 3, 4): unfolded, they are the same grid, so the spherical fits must agree.
  const std::string dir = std::string(HAZE_TEST_DATA_DIR) + "/fit/data/";
  hf::FitOptions o;
  o.order = 6;
  const hf::SphericalFitResult ref = hf::fit_spherical(hf::sphere_grid(hf::read_profile(dir + "ies_2019_full360.ies")), o);
  EXPECT_GT(ref.shape.coefficient(2, 2), 0.05);  // the cos 2C factor is in the fit
  for (const char* f : {"ies_1991_quadrant.ies", "ies_1995_bilateral90.ies", "ies_2002_bilateral0_crlf.ies",
                        "ies_2002_wrap345.ies", "ldt_isym0.ldt", "ldt_isym2.ldt", "ldt_isym3.ldt", "ldt_isym4.ldt"}) {
    const hf::SphericalFitResult r = hf::fit_spherical(hf::sphere_grid(hf::read_profile(dir + f)), o);
    ASSERT_EQ(r.shape.coefficients().size(), ref.shape.coefficients().size()) << f;
    for (std::size_t k = 0; k < ref.shape.coefficients().size(); ++k)
      EXPECT_NEAR(r.shape.coefficients()[k], ref.shape.coefficients()[k], 1e-9) << f << " " << k;
    EXPECT_NEAR(r.scale, ref.scale, 1e-9 * ref.scale) << f;
    EXPECT_NEAR(r.rms_error, ref.rms_error, 1e-9) << f;
  }
}

TEST(SphericalFit, DistributionFileRoundTrip) {
  hf::FitOptions o;
  o.order = 4;
  const hf::SphericalFitResult r = hf::fit_spherical(hf::sphere_grid(known_photometry(683)), o);
  hf::DistributionInfo info;
  info.source_file = "known";
  info.source_format = "test";
  const std::string text = hf::distribution_json(r, info);
  const hf::DistributionFile d = hf::parse_distribution_file(text, "k.json");
  EXPECT_EQ(d.spherical_degree, 4);
  EXPECT_NEAR(d.watt_per_sr, 1.0, 1e-12);
  const SphericalHarmonics back = haze::input::to_spherical_harmonics(d);
  ASSERT_EQ(back.coefficients().size(), 25u);
  for (std::size_t k = 0; k < 25; ++k) EXPECT_EQ(back.coefficients()[k], r.shape.coefficients()[k]);
  EXPECT_THROW(hf::to_cosine_polynomial(d), std::invalid_argument);
  // A legendre file reads as its zonal expansion.
  hf::DistributionFile z;
  z.legendre = {1, 0.5, 0.25};
  EXPECT_EQ(haze::input::to_spherical_harmonics(z).coefficient(2, 0), 0.25);
  EXPECT_EQ(haze::input::to_spherical_harmonics(z).coefficient(2, 1), 0.0);
}

std::string parse_error(const std::string& text) {
  try {
    hf::parse_distribution_file(text, "s.json");
  } catch (const hf::ParseError& e) {
    return e.what();
  }
  return "no error";
}

TEST(SphericalFit, MalformedSphericalFilesAreErrors) {
  const std::string head = R"({"kind": "light_distribution", "form": "spherical", "intensity": {"watt_per_sr": 1}, )";
  EXPECT_EQ(parse_error(head + R"("degree": 1, "spherical_a": [1, 0, 0]})"),
            "s.json: error: expected \"spherical_a\": an array of 4 numbers ((degree + 1)^2) got 3 values");
  EXPECT_EQ(parse_error(head + R"("degree": 65, "spherical_a": [1]})"),
            "s.json: error: expected \"degree\": an integer in [0, 64] in a spherical file got '65'");
  EXPECT_EQ(parse_error(head + R"("degree": 0, "spherical_a": ["x"]})"),
            "s.json: error: expected numbers in \"spherical_a\" got '\"x\"'");
}

struct RunResult {
  int status;
  std::string out, err;
};

RunResult run_fit(const std::string& args) {
  const std::string err_file = ::testing::TempDir() + "haze_spherical_fit_stderr.txt";
  const std::string cmd = std::string(HAZE_BINARY) + " fit " + args + " 2>" + err_file;
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out.append(buf.data(), n);
  const int status = pclose(p);
  std::ifstream in(err_file);
  std::string err((std::istreambuf_iterator<char>(in)), {});
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out, err};
}

TEST(SphericalFit, CliAutoChoosesTheSphericalFormForAsymmetricData) {
  // The known distribution as an IES file with every plane 0..355°.
  const std::string ies = ::testing::TempDir() + "haze_known_asym.ies";
  {
    const hf::Photometry p = known_photometry(800);
    std::ofstream f(ies);
    f.precision(17);
    f << "IESNA:LM-63-2002\n[TEST] synthetic asymmetric\nTILT=NONE\n1 -1 1 " << p.gamma_deg.size() << " "
      << p.c_deg.size() << " 1 2 0 0 0\n1 1 10\n";
    for (double g : p.gamma_deg) f << g << " ";
    f << "\n";
    for (double c : p.c_deg) f << c << " ";
    f << "\n";
    for (const auto& plane : p.intensity_cd) {
      for (double v : plane) f << v << " ";
      f << "\n";
    }
  }
  const std::string out = ::testing::TempDir() + "haze_known_asym.json";
  const std::string png = ::testing::TempDir() + "haze_known_asym.png";
  std::remove(png.c_str());
  const RunResult r = run_fit(ies + " -o " + out + " --form auto --tol 1e-6 --plot " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  {
    // The plot: a PNG of 1700 × 900 pixels (IHDR width and height, big-endian).
    std::ifstream in(png, std::ios::binary);
    std::string head(24, '\0');
    in.read(head.data(), 24);
    ASSERT_EQ(head.substr(1, 3), "PNG");
    auto be32 = [&](int at) {
      return (static_cast<unsigned char>(head[at]) << 24) | (static_cast<unsigned char>(head[at + 1]) << 16) |
             (static_cast<unsigned char>(head[at + 2]) << 8) | static_cast<unsigned char>(head[at + 3]);
    };
    EXPECT_EQ(be32(16), 1700);
    EXPECT_EQ(be32(20), 900);
  }
  EXPECT_NE(r.out.find("spherical degree 4"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("above --asymmetry-warning 10%: fitting every C-plane"), std::string::npos) << r.err;
  const hf::DistributionFile d = hf::read_distribution_file(out);
  ASSERT_EQ(d.spherical_degree, 4);
  const auto a = known_coefficients();
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_NEAR(d.spherical[k], a[k], 1e-9) << k;
  EXPECT_NEAR(d.candela, 800, 1e-7);
  // A symmetric profile keeps the symmetric form under auto.
  const RunResult s = run_fit(std::string(HAZE_TEST_DATA_DIR) + "/fit/data/profile_rotational.csv -o " + out +
                              " --form auto");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.out.find("spherical"), std::string::npos) << s.out;
  EXPECT_NE(s.err.find("symmetric form"), std::string::npos) << s.err;
  // Type B files are refused by the symmetric forms, with the reason.
  const std::string b = ::testing::TempDir() + "haze_type_b.ies";
  {
    std::ofstream f(b);
    f << ies_ab(2, range(-90, 90, 10), range(-90, 90, 15));
  }
  const RunResult e = run_fit(b + " -o " + out + " --form legendre");
  EXPECT_EQ(e.status, 1);
  EXPECT_NE(e.err.find("a type B profile is fitted in the spherical form only"), std::string::npos) << e.err;
}

}  // namespace
