// Profile readers: every IES version and symmetry form and every EULUMDAT symmetry indicator of
// one synthetic luminaire (tests/fit/data/make_profiles.py) read to the same table, and
// malformed files give their exact messages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/symmetric.hpp"

namespace {

using namespace haze::fit;

const std::string data_dir = std::string(HAZE_TEST_DATA_DIR) + "/fit/data/";

// The luminaire of make_profiles.py.
double legendre(int n, double x) {
  double p0 = 1, p1 = x;
  if (n == 0) return 1;
  for (int k = 1; k < n; ++k) {
    const double p2 = ((2 * k + 1) * x * p1 - k * p0) / (k + 1);
    p0 = p1;
    p1 = p2;
  }
  return p1;
}
const double coefficients[] = {1.0, 1.2, 0.9, 0.55, 0.25, 0.08, 0.02};
double synthetic_d(double x) {
  double s = 0;
  for (int n = 0; n < 7; ++n) s += coefficients[n] * legendre(n, x);
  return s;
}
double synthetic(double c_deg, double g_deg, bool rotational) {
  const double d = 500.0 * synthetic_d(std::cos(g_deg * std::numbers::pi / 180));
  return rotational ? d : d * (1 + 0.3 * std::cos(2 * c_deg * std::numbers::pi / 180));
}

void expect_matches_synthetic(const Photometry& p, bool rotational) {
  SCOPED_TRACE(p.source_file);
  ASSERT_EQ(p.gamma_deg.size(), 73u);
  if (rotational) {
    ASSERT_EQ(p.c_deg.size(), 1u);
  } else {
    ASSERT_EQ(p.c_deg.size(), 24u);
    for (std::size_t i = 0; i < 24; ++i) EXPECT_DOUBLE_EQ(p.c_deg[i], 15.0 * i);
  }
  double worst = 0;
  for (std::size_t i = 0; i < p.c_deg.size(); ++i)
    for (std::size_t j = 0; j < p.gamma_deg.size(); ++j) {
      const double ref = synthetic(p.c_deg[i], p.gamma_deg[j], rotational);
      worst = std::max(worst, std::fabs(p.intensity_cd[i][j] - ref) / ref);
    }
  EXPECT_LT(worst, 1e-14);
  // The azimuthal average is I0·D for every form.
  const SymmetricProfile s = azimuthal_average(p);
  ASSERT_EQ(s.theta_deg.size(), 73u);
  for (std::size_t j = 0; j < s.theta_deg.size(); ++j)
    EXPECT_NEAR(s.value[j] / synthetic(0, s.theta_deg[j], true), 1.0, 1e-14) << s.theta_deg[j];
  if (rotational) EXPECT_EQ(s.asymmetry, 0.0);
  else EXPECT_NEAR(s.asymmetry, 0.3 * synthetic(0, 0, true) / (1.3 * synthetic(0, 0, true)), 1e-12);
}

TEST(IesReader, EveryVersionAndSymmetryReadsTheSameTable) {
  const struct {
    const char* file;
    const char* format;
    Symmetry symmetry;
  } cases[] = {
      {"ies_1986_rotational.ies", "IES LM-63-1986", Symmetry::rotational},
      {"ies_1991_quadrant.ies", "IES LM-63-1991", Symmetry::quadrant},
      {"ies_1995_bilateral90.ies", "IES LM-63-1995", Symmetry::bilateral_c90},
      {"ies_2002_bilateral0_crlf.ies", "IES LM-63-2002", Symmetry::bilateral_c0},
      {"ies_2019_full360.ies", "IES LM-63-2019", Symmetry::none},
      {"ies_2002_wrap345.ies", "IES LM-63-2002", Symmetry::none},
  };
  for (const auto& c : cases) {
    const Photometry p = read_profile(data_dir + c.file);
    EXPECT_EQ(p.format, c.format);
    EXPECT_EQ(p.symmetry, c.symmetry) << c.file;
    expect_matches_synthetic(p, c.symmetry == Symmetry::rotational);
  }
}

TEST(IesReader, A1986LabelStartingWithIesIsText) {
  const Photometry p = parse_ies("IES FILE OF A TEST LAMP\nTILT=NONE\n1 1000 1 2 1 1 1 0 0 0\n1 1 10\n0 180\n0\n7 7\n", "old.ies");
  EXPECT_EQ(p.format, "IES LM-63-1986");
  EXPECT_DOUBLE_EQ(p.lamp_flux_lm, 1000.0);
  EXPECT_DOUBLE_EQ(p.intensity_cd[0][1], 7.0);
}

TEST(IesReader, KeywordsMoreLinesAndTilt) {
  const Photometry p = read_profile(data_dir + "ies_2002_bilateral0_crlf.ies");
  EXPECT_EQ(p.keywords.at("[LUMINAIRE]"), "bilateral C0-C180, CRLF line ends,\nTILT=INCLUDE and a ballast factor");
  ASSERT_EQ(p.notes.size(), 1u);
  EXPECT_NE(p.notes[0].find("TILT=INCLUDE"), std::string::npos);
  // Latin-1 header bytes are kept as they are.
  const Photometry q = read_profile(data_dir + "ies_2002_wrap345.ies");
  EXPECT_EQ(q.keywords.at("[TEST]"), "haze synthetic \xb0\xe9\xfc");
}

TEST(LdtReader, EverySymmetryIndicatorReadsTheSameTable) {
  for (int isym = 0; isym <= 4; ++isym) {
    const Photometry p = read_profile(data_dir + "ldt_isym" + std::to_string(isym) + ".ldt");
    EXPECT_EQ(p.format, "EULUMDAT");
    expect_matches_synthetic(p, isym == 1);
  }
  const Photometry p = read_profile(data_dir + "ldt_isym2.ldt");
  EXPECT_DOUBLE_EQ(p.lamp_flux_lm, 2000.0);
  EXPECT_DOUBLE_EQ(p.declared_luminaire_flux_lm, 1600.0);
}

TEST(CsvReader, ReadsAngleAndCandela) {
  const Photometry p = read_profile(data_dir + "profile_rotational.csv");
  EXPECT_EQ(p.format, "CSV");
  expect_matches_synthetic(p, true);
}

TEST(SymmetricModel, UnmeasuredHemisphereIsZero) {
  const Photometry p = read_profile(data_dir + "spot_lower_hemisphere.ies");
  const SymmetricProfile s = azimuthal_average(p);
  ASSERT_EQ(s.theta_deg.size(), 361u);
  EXPECT_EQ(s.theta_deg.back(), 180.0);
  EXPECT_EQ(s.measured[180], 1);
  EXPECT_EQ(s.measured[181], 0);
  EXPECT_EQ(s.value[300], 0.0);
  EXPECT_STREQ(weight_rule_name(s), "Clenshaw-Curtis");
}

TEST(SymmetricModel, UnevenPlaneSpacingIsWeighted) {
  // Planes at C = 0, 10, 90 (quadrant): the interpolant is linear in C, so its average over the
  // quarter turn is ((0+10)/2·(v0+v10) + (90-10)/2·(v10+v90)) / 90.
  Photometry p;
  p.c_deg = {0, 10, 90};
  p.gamma_deg = {0, 180};
  p.intensity_cd = {{1, 1}, {2, 2}, {10, 10}};
  // Unfold by hand as the reader would (quadrant): 0,10,90,170,180,190,270,350.
  p.c_deg = {0, 10, 90, 170, 180, 190, 270, 350};
  p.intensity_cd = {{1, 1}, {2, 2}, {10, 10}, {2, 2}, {1, 1}, {2, 2}, {10, 10}, {2, 2}};
  const SymmetricProfile s = azimuthal_average(p);
  const double expected = (5.0 * (1 + 2) + 40.0 * (2 + 10)) / 90.0;
  EXPECT_NEAR(s.value[0], expected, 1e-14);
}

TEST(SolidAngle, WeightsSumTo4PiAndIntegrateCosinePolynomials) {
  for (const char* f : {"spot_lower_hemisphere.ies", "roadway_TypeII_AEL_ASA15M_bilateral.ies"}) {
    const SymmetricProfile s = azimuthal_average(read_profile(data_dir + f));
    const std::vector<double> w = solid_angle_weights(s);
    double sum = 0, m2 = 0;
    for (std::size_t j = 0; j < w.size(); ++j) {
      sum += w[j];
      const double x = std::cos(s.theta_deg[j] * std::numbers::pi / 180);
      m2 += w[j] * x * x;
    }
    EXPECT_NEAR(sum, 4 * std::numbers::pi, 1e-12) << f;
    EXPECT_NEAR(m2, 4 * std::numbers::pi / 3, 1e-12) << f;  // CC is exact for x² on both grids
  }
}

// --- malformed files: exact messages ---------------------------------------------------------

std::string ies_error(const std::string& text) {
  try {
    parse_ies(text, "bad.ies");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

std::string ldt_error(const std::string& text) {
  try {
    parse_ldt(text, "bad.ldt");
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

const std::string good_head = "IESNA:LM-63-2002\n[TEST] t\nTILT=NONE\n";

TEST(MalformedIes, ExactMessages) {
  EXPECT_EQ(ies_error("IESNA:LM-63-2077\nTILT=NONE\n"),
            "bad.ies:1:1: error: expected IES version line IESNA91, IESNA:LM-63-1995, IESNA:LM-63-2002 or "
            "IES:LM-63-2019 got 'IESNA:LM-63-2077'");
  EXPECT_EQ(ies_error("IESNA:LM-63-2002\n[TEST] t\n"), "bad.ies:3:1: error: expected a 'TILT=' line got end of file");
  EXPECT_EQ(ies_error("IESNA:LM-63-2002\n  TILT=lamp.tlt\n"),
            "bad.ies:2:8: error: expected TILT=NONE or TILT=INCLUDE (a separate TILT file is not supported; copy "
            "its data into the profile with TILT=INCLUDE) got 'lamp.tlt'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 x 1 1 1 0 0 0\n"),
            "bad.ies:4:8: error: expected number of vertical angles (integer >= 2) got 'x'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 1 4 1 0 0 0\n"),
            "bad.ies:4:12: error: expected photometric type 1 (C), 2 (B) or 3 (A) got '4'");
  // Types B and A (converted to the light frame, test_spherical_fit.cpp): their angle ranges.
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 2 2 1 0 0 0\n1 1 10\n10 45 90\n0 90\n1 2 3 4 5 6\n"),
            "bad.ies:6:1: error: expected first vertical angle -90 or 0 (type B) got '10'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 2 3 1 0 0 0\n1 1 10\n-90 0 90\n0 80\n1 2 3 4 5 6\n"),
            "bad.ies:7:3: error: expected last horizontal angle 90 (type A) got '80'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 2 2 1 0 0 0\n1 1 10\n-90 0 100\n0 90\n1 2 3 4 5 6\n"),
            "bad.ies:6:7: error: expected vertical angle in [-90, 90] got '100'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 1 1 1 0 0 0\n1 1 10\n0 45 30\n0\n1 2 3\n"),
            "bad.ies:6:6: error: expected vertical angle greater than the previous one (45) got '30'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 1 1 1 0 0 0\n1 1 10\n0 45 90\n0\n1 -2 3\n"),
            "bad.ies:8:3: error: expected candela value (number >= 0) got '-2'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 1 1 1 0 0 0\n1 1 10\n0 45 90\n0\n1 2\n"),
            "bad.ies:9:1: error: expected candela value (number >= 0) got end of file");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 1 1 1 0 0 0\n1 1 10\n0 45 90\n0\n1 2 3 4\n"),
            "bad.ies:8:7: error: expected end of file after 3 candela values got '4'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 2 1 1 0 0 0\n1 1 10\n0 45 90\n0 120\n1 2 3 4 5 6\n"),
            "bad.ies:7:3: error: expected last horizontal angle 90, 180 or above 180 (type C) got '120'");
  EXPECT_EQ(ies_error(good_head + "1 -1 1 3 1 1 1 0 0 0\n1 1 10\n10 45 90\n0\n1 2 3\n"),
            "bad.ies:6:1: error: expected first vertical angle 0 or 90 (type C) got '10'");
  // Non-printable bytes are escaped in the message.
  EXPECT_EQ(ies_error(good_head + "1 -1 \xff\x01 3 1 1 1 0 0 0\n"),
            "bad.ies:4:6: error: expected candela multiplier (number > 0) got '\\xff\\x01'");
  // CRLF does not shift columns.
  EXPECT_EQ(ies_error("IESNA:LM-63-2002\r\nTILT=NONE\r\n1 -1 1 3 1 1 1 0 0 0\r\n1 0.5 10\r\n0 45 90\r\n0\r\n1 2 z\r\n"),
            "bad.ies:7:5: error: expected candela value (number >= 0) got 'z'");
}

TEST(MalformedLdt, ExactMessages) {
  std::string head = "co\n1\n7\n";
  EXPECT_EQ(ldt_error(head), "bad.ldt:3:1: error: expected symmetry indicator Isym (integer 0 to 4) got '7'");
  EXPECT_EQ(ldt_error("co\n1\n"), "bad.ldt:3:1: error: expected symmetry indicator Isym (integer 0 to 4) got end of file");
  std::string text = read_file_bytes(data_dir + "ldt_isym2.ldt");
  // Replace the first intensity with a word: line 42 + 24 C angles + 73 gamma angles + 1.
  std::size_t pos = 0;
  for (int l = 0; l < 42 + 24 + 73; ++l) pos = text.find('\n', pos) + 1;
  text.replace(pos, text.find('\r', pos) - pos, "abc");
  EXPECT_EQ(ldt_error(text), "bad.ldt:140:1: error: expected luminous intensity in cd/klm (number >= 0) got 'abc'");
}

TEST(MalformedCsv, ExactMessages) {
  auto csv_error = [](const std::string& t) {
    try {
      parse_csv_profile(t, "bad.csv");
    } catch (const ParseError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(csv_error("angle,cd\n0,10\n5,x\n"), "bad.csv:3:3: error: expected intensity in cd (number >= 0) got 'x'");
  EXPECT_EQ(csv_error("0,10\n5,1,2\n"), "bad.csv:2:5: error: expected 2 fields (angle in degrees, intensity in cd) got '2'");
  EXPECT_EQ(csv_error("3,10\n5,1\n"), "bad.csv:1:1: error: expected first angle 0 (the axis) got '3'");
  EXPECT_EQ(csv_error("0,10\n0,1\n"), "bad.csv:2:1: error: expected angle greater than the previous one (0) got '0'");
}

TEST(ReadProfile, UnknownExtensionAndMissingFile) {
  try {
    read_profile("x.txt");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "x.txt: error: expected a file name ending in .ies, .ldt or .csv got 'x.txt'");
  }
  try {
    read_profile("/nonexistent/x.ies");
    FAIL();
  } catch (const ParseError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/x.ies: error: expected a readable file got '/nonexistent/x.ies'");
  }
}

}  // namespace

namespace {

// Prefixes of the test profiles (about 300 cuts each) and single-byte corruptions (about 100
// places, 5 bytes each) either
// read or throw ParseError: no other exception, no crash.
TEST(ReaderRobustness, TruncatedAndCorruptedFilesGiveParseErrors) {
  const char* files[] = {"ies_1986_rotational.ies", "ies_1991_quadrant.ies", "ies_2002_bilateral0_crlf.ies",
                         "ies_2002_wrap345.ies", "ldt_isym2.ldt", "ldt_isym3.ldt", "profile_rotational.csv"};
  int parse_errors = 0;
  for (const char* f : files) {
    const std::string text = read_file_bytes(data_dir + f);
    const std::string name(f);
    auto parse = [&](const std::string& t) {
      try {
        if (name.ends_with(".ies")) parse_ies(t, name);
        else if (name.ends_with(".ldt")) parse_ldt(t, name);
        else parse_csv_profile(t, name);
      } catch (const ParseError& e) {
        ++parse_errors;
        EXPECT_EQ(std::string(e.what()).rfind(name + ":", 0), 0u) << e.what();
      }
    };
    const std::size_t step = std::max<std::size_t>(7, text.size() / 300);
    for (std::size_t cut = 0; cut < text.size(); cut += step) parse(text.substr(0, cut));
    for (std::size_t at = 0; at < text.size(); at += std::max<std::size_t>(53, text.size() / 100)) {
      for (char c : {'x', '-', '\n', '\0', '9'}) {
        std::string t = text;
        t[at] = c;
        parse(t);
      }
    }
  }
  EXPECT_GT(parse_errors, 1000);
}

TEST(SymmetricModel, UpperHemisphereFileIsZeroBelow) {
  const Photometry p = parse_ies("IESNA:LM-63-2002\nTILT=NONE\n1 -1 1 3 1 1 1 0 0 0\n1 1 10\n90 135 180\n0\n4 5 6\n",
                                 "up.ies");
  const SymmetricProfile s = azimuthal_average(p);
  ASSERT_EQ(s.theta_deg.size(), 5u);  // 0, 45 (fill at the file's first spacing), 90, 135, 180
  EXPECT_EQ(s.theta_deg[1], 45.0);
  EXPECT_EQ(s.value[0], 0.0);
  EXPECT_EQ(s.value[1], 0.0);
  EXPECT_EQ(s.measured[1], 0);
  EXPECT_EQ(s.value[2], 4.0);
  EXPECT_EQ(s.value[4], 6.0);
}

}  // namespace
