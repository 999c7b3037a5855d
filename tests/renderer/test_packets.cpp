// Packet tracing (Integrator::trace_packet, the render loop's path) against ray-by-ray
// tracing (Integrator::trace) on the shipped scenes.
//
// The two use different Embree kernels (16-wide packets against single rays), which may
// round a ray grazing an edge differently; everywhere else they must give the same image.
// The test traces the camera rays of each scene's 4×4 pixel blocks over a 32×32 grid of
// blocks both ways and requires: every value finite; the radiance, the distance and the lit
// intervals equal to 1e-12 relative on all but 0.5% of the rays; and a second packet trace
// of the same rays bit for bit equal to the first.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;

const std::string scenes_dir = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/";

bool close(double a, double b) {
  if (a == b) return true;  // also +∞ == +∞
  return std::abs(a - b) <= 1e-12 * std::max({std::abs(a), std::abs(b), 1e-300});
}

class PacketScene : public ::testing::TestWithParam<const char*> {};

TEST_P(PacketScene, PacketsAgreeWithSingleRays) {
  const Scene scene = load_scene(scenes_dir + GetParam() + ".toml");
  const Integrator integrator(scene, "closed-form", "exact");
  TraceState single = integrator.make_state(), packet = integrator.make_state();
  const int blocks = 32, lights = static_cast<int>(scene.lights.size());
  int rays = 0, differ = 0, stats_differ = 0;
  for (int by = 0; by < blocks; ++by)
    for (int bx = 0; bx < blocks; ++bx) {
      haze::shadows::Ray r[16];
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) {
          // 4×4 neighbouring pixels at the block's place in the frame.
          const double x = (bx + 0.5) * scene.camera.width / blocks - 2 + i + 0.5;
          const double y = (by + 0.5) * scene.camera.height / blocks - 2 + j + 0.5;
          r[4 * j + i] = integrator.camera_ray(x, y);
        }
      RaySample p[16], again[16];
      integrator.trace_packet(r, 16, packet, p);
      const std::vector<double> fractions = packet.packet_lit_fraction();
      const std::vector<int> bounds = packet.packet_boundaries();
      integrator.trace_packet(r, 16, packet, again);
      for (int k = 0; k < 16; ++k) {
        ++rays;
        const RaySample s = integrator.trace(r[k], single);
        const Rgb a = p[k].radiance(), b = s.radiance(), c = again[k].radiance();
        bool same = close(p[k].z, s.z) && p[k].lit_intervals == s.lit_intervals;
        for (int ch = 0; ch < 3; ++ch) {
          ASSERT_TRUE(std::isfinite(a[ch]) && std::isfinite(b[ch]));
          ASSERT_GE(a[ch], 0);
          ASSERT_EQ(a[ch], c[ch]) << "packet trace not repeatable";
          same = same && close(a[ch], b[ch]);
        }
        ASSERT_EQ(p[k].z, again[k].z);
        for (int l = 0; l < lights; ++l) {
          ASSERT_EQ(fractions[k * lights + l], packet.packet_lit_fraction()[k * lights + l]);
          ASSERT_EQ(bounds[k * lights + l], packet.packet_boundaries()[k * lights + l]);
          if (!close(fractions[k * lights + l], single.lit_fraction()[l]) ||
              bounds[k * lights + l] != single.shadow_boundaries()[l])
            ++stats_differ;
        }
        if (!same) ++differ;
      }
    }
  RecordProperty("rays_differing", differ);
  std::printf("%s: %d of %d rays differ between packet and single-ray tracing (%d light stats)\n",
              GetParam(), differ, rays, stats_differ);
  EXPECT_LE(differ, rays / 200);
  EXPECT_LE(stats_differ, rays * lights / 200);
}

INSTANTIATE_TEST_SUITE_P(Scenes, PacketScene,
                         ::testing::Values("default", "alley_thick", "underwater", "stage", "fence",
                                           "window_shafts", "open_wall"));

// A packet with fewer than 16 rays, and rays that escape: the same as single rays.
TEST(Packets, PartialPacketsAndEscapingRays) {
  const Scene scene = load_scene(scenes_dir + "stage.toml");
  const Integrator integrator(scene, "closed-form", "exact");
  TraceState single = integrator.make_state(), packet = integrator.make_state();
  for (int n : {1, 3, 5, 11}) {
    haze::shadows::Ray r[16];
    for (int k = 0; k < n; ++k)  // the top rows: rays that leave the stage
      r[k] = integrator.camera_ray(0.5 + 37.0 * k, 0.5 + 3.0 * k);
    RaySample p[16];
    integrator.trace_packet(r, n, packet, p);
    for (int k = 0; k < n; ++k) {
      const Rgb a = p[k].radiance(), b = integrator.trace(r[k], single).radiance();
      for (int ch = 0; ch < 3; ++ch) EXPECT_TRUE(close(a[ch], b[ch])) << n << " " << k;
    }
  }
}

}  // namespace
