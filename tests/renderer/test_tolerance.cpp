// Renders at a requested tolerance: the graded and adaptive quadratures (methods/quadrature.hpp)
// at TOL, on every lit interval of every pixel, against the closed form (exact to ~1e-12), pixel
// by pixel in the mixed error of conventions §3 with the pixel's bound B over its whole ray.
// Each segment's error is at most TOL·(|L_i| + 1e-3·B_i), the L_i are non-negative and the B_i
// of a ray's lit intervals add up to at most the whole ray's B, so every pixel must be within TOL
// (plus the float32 rounding of the two images, ≤ 1.2e-7 relative). The scene has an occluder,
// so the rays are split into several lit intervals by the exact shadows. And `haze render
// --tolerance` as a user gives it: the method it runs, and the refusals.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "haze/airlight/geometry.hpp"
#include "haze/airlight/method.hpp"
#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;

constexpr double inf = std::numeric_limits<double>::infinity();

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
  const PointLight& light = scene.lights[0];
  RenderOptions opt;
  opt.shadows = "exact";
  opt.method = "closed-form";
  const Frame closed = render(scene, opt);
  const Integrator integ(scene, "closed-form", "exact");
  const double max_phase = scene.medium.phase.max_abs(), max_d = light.distribution.max_abs();
  const haze::renderer::Rgb sigma_t = scene.medium.sigma_t();
  for (const char* method : {"graded:1e-3", "graded:1e-6", "gk:1e-6"}) {
    opt.method = method;
    const Frame f = render(scene, opt);
    ASSERT_EQ(f.channels, closed.channels);
    const double tol = std::stod(std::string(method).substr(std::string(method).find(':') + 1));
    double worst = 0;
    int differ = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 24; ++x) {
        const auto ray = integ.camera_ray(x + 0.5, y + 0.5);
        const auto g = haze::airlight::ray_light_geometry(ray.origin, ray.dir, light.position, light.axis);
        for (int c = 0; c < 3; ++c) {
          // B over the whole ray (the box is the only surface; a bound over [0, ∞) is larger).
          const double b = scene.medium.sigma_s[c] * light.intensity[c] *
                           haze::airlight::segment_bound(g, sigma_t[c], 0, inf, max_phase, max_d);
          const double a = f.at(x, y, 3 + c), ref = closed.at(x, y, 3 + c);
          const double err = std::abs(a - ref) / (std::abs(ref) + 1e-3 * b);
          worst = std::max(worst, err);
          differ += a != ref;
        }
      }
    EXPECT_LE(worst, tol + 1.2e-7) << method;
    if (tol >= 1e-3) {
      EXPECT_GT(differ, 0) << method << ": identical images cannot show the tolerance at work";
    }
    std::printf("  %-12s worst pixel mixed error %.2e (%d of %d values differ)\n", method, worst, differ, 16 * 24 * 3);
  }
}

// Runs `haze ARGS`; its exit code, and stdout with stderr into *out.
int run(const std::string& args, std::string* out) {
  const std::string cmd = std::string(HAZE_BINARY) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) out->append(buf.data(), n);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Tolerance, RenderCommandTakesItForMethodsThatHaveOne) {
  const std::string scene = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/default.toml";
  const std::string out_file = testing::TempDir() + "haze_tolerance_test.png";
  std::string out;
  EXPECT_EQ(run("render " + scene + " -o " + out_file + " --method graded --tolerance 1e-3 --crop 0,8,0,8", &out), 0)
      << out;
  EXPECT_NE(out.find("graded:0.001"), std::string::npos) << out;  // the method it ran, named
  out.clear();
  EXPECT_EQ(run("render " + scene + " -o " + out_file + " --method gauss:8 --tolerance 1e-3", &out), 2);
  EXPECT_NE(out.find("haze render: error: --tolerance: method 'gauss:8' takes no tolerance"), std::string::npos)
      << out;
  out.clear();
  EXPECT_EQ(run("render " + scene + " -o " + out_file + " --method mc --tolerance 1e-3", &out), 2);
  EXPECT_NE(out.find("--tolerance: the Monte Carlo reference takes no tolerance"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(run("render " + scene + " -o " + out_file + " --method graded --tolerance 0.5", &out), 2);
  EXPECT_NE(out.find("tol must be a number in [1e-14, 0.1], got 0.5"), std::string::npos) << out;
  std::remove(out_file.c_str());
}

}  // namespace
