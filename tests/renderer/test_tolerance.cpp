// Renders at a requested tolerance: the graded and adaptive quadratures (methods/quadrature.hpp)
// at TOL, on every lit interval of every pixel, against the closed form (exact to ~1e-12), pixel
// by pixel in the mixed error of conventions §3 with the pixel's bound B over its whole ray.
// Each segment's error is at most TOL·(|L_i| + 1e-3·B_i), the L_i are non-negative and the B_i
// of a ray's lit intervals add up to at most the whole ray's B, so every pixel must be within TOL
// (plus the float32 rounding of the two images, ≤ 1.2e-7 relative). The scene has an occluder,
// so the rays are split into several lit intervals by the exact shadows. And `haze render
// --tolerance` as a user gives it: the method it runs, and the refusals.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "haze/renderer/render.hpp"
#include "medium_pixels.hpp"
#include "../support/haze_process.hpp"

namespace {

using namespace haze::renderer;

const char* scene_text = R"(
[camera]
position = [0, 1, 6]
look_at = [0, 1, 0]
resolution = [24, 16]
vfov = 60
[medium]
sigma_s = [0.05, 0.2, 0.6]
sigma_a = 0.02
phase = {hg = 0.6, order = 8}
[[light]]
position = [0.4, 2.2, -0.5]
axis = [0.3, -1, 0.2]
intensity = [10, 20, 30]
distribution = {spot = 6}
[[object]]
shape = "box"
size = [1.0, 0.2, 1.2]
translate = [-0.1, 1.3, -0.4]
)";

TEST(Tolerance, QuadratureRendersStayWithinTheirToleranceOfTheClosedForm) {
  const Scene scene = parse_scene(scene_text, "tolerance.toml", ".");
  RenderOptions opt;
  opt.shadows = "exact";
  opt.method = "closed-form";
  const Frame closed = render(scene, opt);
  for (const char* method : {"graded:1e-3", "graded:1e-6", "gk:1e-6"}) {
    opt.method = method;
    const Frame f = render(scene, opt);
    ASSERT_EQ(f.channels, closed.channels);
    const double tol = std::stod(std::string(method).substr(std::string(method).find(':') + 1));
    int differ = 0;
    for (std::size_t i = 0; i < f.pixels.size(); ++i) differ += f.pixels[i] != closed.pixels[i];
    const double worst = haze::test::worst_medium_mixed_error(scene, f, closed);
    EXPECT_LE(worst, tol + 1.2e-7) << method;
    if (tol >= 1e-3) {
      EXPECT_GT(differ, 0) << method << ": identical images cannot show the tolerance at work";
    }
    std::printf("  %-12s worst pixel mixed error %.2e (%d of %zu values differ)\n", method, worst, differ,
                f.pixels.size());
  }
}

TEST(Tolerance, RenderCommandTakesItForMethodsThatHaveOne) {
  const std::string scene = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/default.toml";
  const std::string out_file = testing::TempDir() + "haze_tolerance_test.png";
  haze::test::RunResult r =
      haze::test::run_haze("render " + scene + " -o " + out_file + " --method graded --tolerance 1e-3 --crop 0,8,0,8");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("graded:0.001"), std::string::npos) << r.out;  // the method it ran, named
  r = haze::test::run_haze("render " + scene + " -o " + out_file + " --method gauss:8 --tolerance 1e-3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("haze render: error: --tolerance: method 'gauss:8' takes no tolerance"), std::string::npos)
      << r.out;
  r = haze::test::run_haze("render " + scene + " -o " + out_file + " --method mc --tolerance 1e-3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("--tolerance: the Monte Carlo reference takes no tolerance"), std::string::npos) << r.out;
  r = haze::test::run_haze("render " + scene + " -o " + out_file + " --method graded --tolerance 0.5");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.out.find("tol must be a number in [1e-14, 0.1], got 0.5"), std::string::npos) << r.out;
  std::remove(out_file.c_str());
}

}  // namespace
