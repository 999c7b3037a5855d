// The scenes shipped in scenes/: they parse, and the closed form agrees with the Monte Carlo
// reference within its noise on the same camera rays.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;

const std::string scenes_dir = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/";

class ShippedScene : public ::testing::TestWithParam<const char*> {};

// On a 12×12 grid of pixel centres, per channel, the summed difference between 1000 MC samples
// per pixel and the closed form (exact shadows, the default) is within 4 standard errors of
// the sum. The Monte Carlo reference shadows by shadow rays, independently of the volumes.
TEST_P(ShippedScene, ClosedFormAgreesWithMonteCarlo) {
  const Scene scene = load_scene(scenes_dir + GetParam() + ".toml");
  EXPECT_FALSE(scene.lights.empty());
  const Integrator cf(scene, "closed-form", "exact");
  const Integrator mc(scene, "mc", "none");
  TraceState state = cf.make_state();
  std::mt19937_64 rng(1);
  const int grid = 12, n = 1000;
  double diff[3] = {}, var[3] = {}, total[3] = {};
  for (int gy = 0; gy < grid; ++gy)
    for (int gx = 0; gx < grid; ++gx) {
      const auto ray = cf.camera_ray((gx + 0.5) * scene.camera.width / grid,
                                     (gy + 0.5) * scene.camera.height / grid);
      const Rgb exact = cf.trace(ray, state).medium;
      double s[3] = {}, s2[3] = {};
      for (int k = 0; k < n; ++k) {
        const Rgb l = mc.trace_mc(ray, rng).medium;
        for (int c = 0; c < 3; ++c) s[c] += l[c], s2[c] += l[c] * l[c];
      }
      for (int c = 0; c < 3; ++c) {
        const double mean = s[c] / n;
        diff[c] += mean - exact[c];
        var[c] += (s2[c] / n - mean * mean) / (n - 1);
        total[c] += exact[c];
      }
    }
  for (int c = 0; c < 3; ++c) {
    EXPECT_GT(total[c], 0) << c;
    EXPECT_LE(std::abs(diff[c]), 4 * std::sqrt(var[c]))
        << GetParam() << " channel " << c << ": closed form " << total[c] << ", mc - cf " << diff[c];
  }
}

INSTANTIATE_TEST_SUITE_P(Scenes, ShippedScene,
                         ::testing::Values("default", "alley_thick", "alley_thin", "underwater", "searchlight",
                                           "stage", "fence", "window_shafts", "open_wall", "gltf/room"));

}  // namespace
