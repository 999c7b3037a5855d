// Renders at total order N = N_Φ + N_D > 8 (Henyey-Greenstein truncated at order 12 times a
// spot ς^8: N = 20, the split-product branch of ClosedFormMethod::prepare), with the default
// closed form, against the same render with 1024-node Gauss-Legendre quadrature in the light
// angle (numerical.hpp: another code path, which never forms the trigonometric coefficients
// γ_k), pixel by pixel in the mixed error of conventions §3. Once with the plain spot (the
// renderer's packet path, closed form batched across rays) and once with a one-sided spot
// (the piecewise splitter over the scalar closed form). The two methods agree to float
// rounding (measured: identical floats on this image); dropping the top harmonic γ_N in
// prepare() gives mixed errors of 2.7e-4 (plain spot) and 4.7e-4 (one-sided spot).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "haze/renderer/render.hpp"
#include "medium_pixels.hpp"

namespace {

using namespace haze::renderer;

std::string scene_text(const std::string& distribution) {
  return R"(
[camera]
position = [0, 1, 6]
look_at = [0, 1, 0]
resolution = [24, 16]
vfov = 60
[medium]
sigma_s = [0.05, 0.1, 0.2]
sigma_a = 0.02
phase = {hg = 0.7, order = 12}
[[light]]
position = [0.4, 2.2, -0.5]
axis = [0.3, -1, 0.2]
intensity = [10, 20, 30]
distribution = )" + distribution + "\n";
}

TEST(HighOrder, ClosedFormRenderMatchesGaussQuadratureAtTotalOrder20) {
  for (const char* distribution : {"{spot = 8}", "{spot = 8, cutoff = 0}"}) {
    const Scene scene = parse_scene(scene_text(distribution), "high_order.toml", ".");
    const PointLight& light = scene.lights[0];
    ASSERT_EQ(scene.medium.phase.order() + light.distribution.order(), 20);
    ASSERT_EQ(light.distribution.is_polynomial(), std::string(distribution) == "{spot = 8}");
    RenderOptions opt;
    opt.shadows = "none";
    opt.method = "closed-form";
    const Frame closed = render(scene, opt);
    opt.method = "gauss:1024";
    const Frame gauss = render(scene, opt);
    ASSERT_EQ(closed.channels, gauss.channels);
    double brightest = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 24; ++x)
        for (int c = 0; c < 3; ++c) {
          ASSERT_GT(gauss.at(x, y, 3 + c), 0) << x << "," << y;
          ASSERT_EQ(closed.at(x, y, c), closed.at(x, y, 3 + c));  // all of it is medium radiance
          brightest = std::max(brightest, static_cast<double>(gauss.at(x, y, 3 + c)));
        }
    const double worst = haze::test::worst_medium_mixed_error(scene, closed, gauss);
    // float pixels: ~6e-8 relative rounding on each side.
    EXPECT_LT(worst, 1e-6) << distribution << " (brightest pixel " << brightest << ")";
  }
}

}  // namespace
