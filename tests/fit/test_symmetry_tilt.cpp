// EULUMDAT symmetry indicators 0-4 on hand-written four-plane files whose unfolded planes and
// azimuthal averages are worked out by hand, and IES TILT=INCLUDE factors applied at a tilt.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "haze/fit/parse_error.hpp"
#include "haze/fit/profile.hpp"
#include "haze/fit/symmetric.hpp"

namespace {

using namespace haze::fit;

// A EULUMDAT file with Mc = 4 planes (C0, C90, C180, C270, Dc = 90), Ng = 3 angles (γ 0, 90, 180),
// one lamp set of 1000 lm and conversion factor 1 (so cd/klm = cd), storing `planes` (two
// values each, γ = 0 and 90; γ = 180 is 0) in the order the file gives them.
std::string ldt(int isym, const std::vector<std::array<double, 2>>& planes) {
  std::ostringstream o;
  o << "hand written\n1\n" << isym << "\n4\n90\n3\n90\nR\nname\nnumber\nfile.ldt\ndate\n";
  for (int i = 0; i < 10; ++i) o << "0\n";                // dimensions, heights, DFF
  o << "100\n1\n0\n1\n1\nlamp\n1000\n3000K\n80\n10\n";   // LOR, conversion, tilt, one lamp set
  for (int i = 0; i < 10; ++i) o << "0\n";                // direct ratios
  o << "0\n90\n180\n270\n0\n90\n180\n";                    // C angles, γ angles
  for (const auto& p : planes) o << p[0] << "\n" << p[1] << "\n0\n";
  return o.str();
}

struct Expected {
  int isym;
  std::vector<std::array<double, 2>> stored;  // in file order
  std::array<std::array<double, 2>, 4> at;    // unfolded: C0, C90, C180, C270
  std::array<double, 2> average;              // (1/4) Σ over the four planes, γ = 0 and 90
};

// Plane values C0 (10, 20), C90 (30, 40), C180 (50, 60), C270 (70, 80) where stored. With four
// evenly spaced planes the azimuthal (trapezoid) average is the plain mean of the four.
const Expected cases[] = {
    // 0: all four planes, C0 first.  (10+30+50+70)/4 = 40, (20+40+60+80)/4 = 50.
    {0, {{10, 20}, {30, 40}, {50, 60}, {70, 80}}, {{{10, 20}, {30, 40}, {50, 60}, {70, 80}}}, {40, 50}},
    // 1: one plane for every azimuth.
    {1, {{10, 20}}, {{{10, 20}, {10, 20}, {10, 20}, {10, 20}}}, {10, 20}},
    // 2: C0, C90, C180; C270 mirrors C90 about the C0-C180 plane. (10+30+50+30)/4 = 30, 40.
    {2, {{10, 20}, {30, 40}, {50, 60}}, {{{10, 20}, {30, 40}, {50, 60}, {30, 40}}}, {30, 40}},
    // 3: Mc1 = 3Mc/4 + 1 = 4 (C270) to Mc2 = Mc1 + Mc/2 = 6, wrapping: C270, C0, C90; C180
    // mirrors C0 about the C90-C270 plane. (10+30+10+70)/4 = 30, (20+40+20+80)/4 = 40.
    {3, {{70, 80}, {10, 20}, {30, 40}}, {{{10, 20}, {30, 40}, {10, 20}, {70, 80}}}, {30, 40}},
    // 4: C0, C90; C180 mirrors C0, C270 mirrors C90. (10+30+10+30)/4 = 20, (20+40+20+40)/4 = 30.
    {4, {{10, 20}, {30, 40}}, {{{10, 20}, {30, 40}, {10, 20}, {30, 40}}}, {20, 30}},
};

TEST(LdtSymmetry, HandWrittenFilesUnfoldAndAverageAsComputedByHand) {
  for (const Expected& e : cases) {
    const Photometry p = parse_ldt(ldt(e.isym, e.stored), "hand.ldt");
    if (e.isym == 1) {
      ASSERT_EQ(p.c_deg.size(), 1u);
    } else {
      ASSERT_EQ(p.c_deg.size(), 4u) << e.isym;
      for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(p.c_deg[i], 90.0 * i) << e.isym;
        EXPECT_EQ(p.intensity_cd[i][0], e.at[i][0]) << "Isym " << e.isym << " C" << 90 * i;
        EXPECT_EQ(p.intensity_cd[i][1], e.at[i][1]) << "Isym " << e.isym << " C" << 90 * i;
        EXPECT_EQ(p.intensity_cd[i][2], 0.0);
      }
    }
    const SymmetricProfile s = azimuthal_average(p);
    ASSERT_EQ(s.value.size(), 3u);
    EXPECT_DOUBLE_EQ(s.value[0], e.average[0]) << e.isym;
    EXPECT_DOUBLE_EQ(s.value[1], e.average[1]) << e.isym;
    EXPECT_EQ(s.value[2], 0.0);
  }
}

TEST(LdtSymmetry, Isym3NeedsTheC270StartPlane) {
  // Isym 3 reads its first stored plane from C270: a C-angle list whose fourth angle is not 270
  // is refused, naming it.
  std::string text = ldt(3, cases[3].stored);
  const std::string angles = "0\n90\n180\n270\n0\n90\n180\n";
  text.replace(text.find(angles), angles.size(), "0\n90\n180\n260\n0\n90\n180\n");
  try {
    parse_ldt(text, "bad.ldt");
    FAIL() << "no error";
  } catch (const ParseError& e) {
    EXPECT_EQ(std::string(e.what()),
              "bad.ldt:46:1: error: expected C angle 270 (Isym 3 stores C planes from C270 through C0 to C90) got '260'");
  }
}

// ---- TILT=INCLUDE --------------------------------------------------------------------------

// One plane, γ 0 and 90 at 100 and 50 cd; TILT factors 1, 0.8, 0.5 at 0°, 45°, 90°.
const std::string tilted =
    "IESNA:LM-63-2002\n[TEST] t\nTILT=INCLUDE\n1\n3\n0 45 90\n1 0.8 0.5\n1 -1 1 2 1 1 2 0 0 0\n1 1 10\n0 90\n0\n100 50\n";

TEST(IesTilt, FactorsAppliedAtTheTiltAngle) {
  // factor(0) = 1, factor(45) = 0.8, factor(67.5) = (0.8 + 0.5)/2 = 0.65, factor(90) = 0.5.
  for (const auto& [tilt, factor] : {std::pair{0.0, 1.0}, {45.0, 0.8}, {67.5, 0.65}, {90.0, 0.5}, {22.5, 0.9}}) {
    const Photometry p = parse_ies(tilted, "t.ies", tilt);
    ASSERT_EQ(p.intensity_cd.size(), 1u);
    EXPECT_NEAR(p.intensity_cd[0][0], 100 * factor, 1e-12) << tilt;
    EXPECT_NEAR(p.intensity_cd[0][1], 50 * factor, 1e-12) << tilt;
    ASSERT_EQ(p.notes.size(), 1u);
    EXPECT_NE(p.notes[0].find("multiplied by"), std::string::npos) << p.notes[0];
  }
  EXPECT_EQ(parse_ies(tilted, "t.ies", 45).notes[0],
            "TILT=INCLUDE: candela values multiplied by 0.8, the lamp's factor at a luminaire tilt of 45 degrees "
            "(lamp-to-luminaire geometry 1)");
}

std::string ies_error(const std::string& text, double tilt) {
  try {
    parse_ies(text, "t.ies", tilt);
  } catch (const ParseError& e) {
    return e.what();
  }
  return "no error";
}

TEST(IesTilt, TiltOutsideTheTableAndBadFactorsAreErrors) {
  EXPECT_EQ(ies_error(tilted, 95),
            "t.ies:6:6: error: expected TILT angles that cover the luminaire tilt of 95 degrees (haze fit --tilt) got '90'");
  EXPECT_EQ(ies_error(tilted, -5),
            "t.ies:6:1: error: expected TILT angles that cover the luminaire tilt of -5 degrees (haze fit --tilt) got '0'");
  std::string bad = tilted;
  bad.replace(bad.find("1 0.8 0.5"), 9, "1 -0.8 0.5");
  EXPECT_EQ(ies_error(bad, 0), "t.ies:7:3: error: expected TILT multiplying factor (number >= 0) got '-0.8'");
  bad = tilted;
  bad.replace(bad.find("0 45 90"), 7, "0 45 40");
  EXPECT_EQ(ies_error(bad, 0), "t.ies:6:6: error: expected TILT angle greater than the previous one (45) got '40'");
}

TEST(IesTilt, HazeFitTiltOptionScalesTheIntensity) {
  std::string dir = ::testing::TempDir() + "haze_tilt_XXXXXX";
  dir = mkdtemp(dir.data());
  {
    std::ofstream f(dir + "/t.ies");
    f << tilted;
  }
  auto candela = [&](const std::string& tilt) {
    const std::string out = dir + "/t" + tilt + ".json";
    const std::string cmd = std::string(HAZE_BINARY) + " fit " + dir + "/t.ies --tilt " + tilt + " -o " + out +
                            " >/dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::ifstream in(out);
    std::stringstream text;
    text << in.rdbuf();
    const std::string s = text.str();
    const std::size_t at = s.find("\"candela\": ");
    return at == std::string::npos ? -1.0 : std::stod(s.substr(at + 11));
  };
  const double upright = candela("0"), tilted45 = candela("45");
  ASSERT_GT(upright, 0);
  EXPECT_NEAR(tilted45 / upright, 0.8, 1e-12);
}

}  // namespace
