// Exact shadows on the shipped scenes against brute force: dense shadow rays along the ray.
//
// For random camera rays of each scene and each light, visibility is tested with 10^5
// shadow rays at points evenly spaced along [0, t_s] (in the angle seen from the light when
// the ray escapes). Every point farther than one spacing from a boundary of the exact lit
// intervals must agree with them; the lit lengths then agree within the spacing per
// boundary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;
namespace al = haze::airlight;
using haze::Vec3;

const std::string scenes_dir = std::string(HAZE_TEST_DATA_DIR) + "/../scenes/";

class ExactShadowScene : public ::testing::TestWithParam<const char*> {};

TEST_P(ExactShadowScene, AgreesWithDenseShadowRays) {
  const Scene scene = load_scene(scenes_dir + GetParam() + ".toml");
  const Integrator integrator(scene, "closed-form", "exact");
  const auto exact = haze::shadows::make_shadow_method(
      "exact", integrator.ray_scene(), scene_meshes(scene), {});
  const haze::shadows::RayScene& rays = integrator.ray_scene();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const int n = 100000;
  int boundaries_seen = 0, rays_tested = 0;
  std::vector<haze::shadows::Interval> lit;
  for (int k = 0; k < 6; ++k) {
    const auto ray = integrator.camera_ray(u(rng) * scene.camera.width, u(rng) * scene.camera.height);
    const double t_s = rays.intersect(ray).t;
    for (const PointLight& light : scene.lights) {
      exact->lit_intervals(ray, light.position, t_s, lit);
      // Sample points: t(φ) = x_h + h·tan φ over the angle range, which is also even in t
      // for a finite segment when mapped back (the spacing is measured in φ).
      const Vec3 w = light.position - ray.origin;
      const double x_h = haze::dot(w, ray.dir);
      const double h = std::max(haze::length(w - x_h * ray.dir), 1e-9);
      const double phi0 = std::atan2(-x_h, h);
      const double phi1 = std::isinf(t_s) ? std::numbers::pi / 2 : std::atan2(t_s - x_h, h);
      const double dphi = (phi1 - phi0) / n;
      auto t_of = [&](double phi) { return x_h + h * std::tan(phi); };
      auto in_lit = [&](double t) {
        for (const auto& iv : lit)
          if (t >= iv.t0 && t <= iv.t1) return true;
        return false;
      };
      // Boundaries in φ, to skip sample points next to them.
      std::vector<double> b;
      for (const auto& iv : lit) {
        if (iv.t0 > 0) b.push_back(std::atan2(iv.t0 - x_h, h));
        if (iv.t1 < t_s) b.push_back(std::atan2(iv.t1 - x_h, h));
      }
      boundaries_seen += static_cast<int>(b.size());
      int disagree = 0;
      for (int i = 0; i < n; ++i) {
        const double phi = phi0 + (i + 0.5) * dphi;
        bool near = false;
        for (double x : b) near = near || std::abs(phi - x) <= 1.5 * dphi;
        if (near) continue;
        const double t = t_of(phi);
        if (!(t > 0 && t < t_s)) continue;
        const Vec3 q = ray.origin + t * ray.dir - light.position;
        const double d = haze::length(q);
        const bool visible = !(d > 0) || !rays.occluded({light.position, (1.0 / d) * q}, 0, d * (1 - 1e-7));
        disagree += visible != in_lit(t);
      }
      EXPECT_EQ(disagree, 0) << GetParam() << " ray " << k;
      ++rays_tested;
    }
  }
  EXPECT_GT(rays_tested, 0);
  if (std::string(GetParam()) != "underwater") {
    EXPECT_GT(boundaries_seen, 0) << "the rays must cross shadows";
  }
}

// The per-light shadow AOVs: lit fraction in [0, 1], boundary counts that are whole numbers
// at 1 spp, and many boundaries behind the fence's slats.
TEST(ExactShadows, PerLightAovsShowTheFencesGaps) {
  Scene scene = load_scene(scenes_dir + "fence.toml");
  scene.camera.width = 64;
  scene.camera.height = 48;
  RenderOptions options;
  options.shadows = "exact";
  const Frame f = render(scene, options);
  const auto channel = [&](const std::string& name) {
    const auto it = std::find(f.channels.begin(), f.channels.end(), name);
    EXPECT_NE(it, f.channels.end()) << name;
    return static_cast<int>(it - f.channels.begin());
  };
  const int lit = channel("lit_fraction.L0"), bounds = channel("shadow_boundaries.L0");
  int most = 0, partly_lit = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      const float fr = f.at(x, y, lit), b = f.at(x, y, bounds);
      EXPECT_GE(fr, 0.0f);
      EXPECT_LE(fr, 1.0f);
      EXPECT_EQ(b, std::round(b));
      most = std::max(most, static_cast<int>(b));
      partly_lit += fr > 0.01f && fr < 0.99f;
    }
  EXPECT_GE(most, 6) << "rays along the fence cross several light sheets";
  EXPECT_GT(partly_lit, 64 * 48 / 10);
}

INSTANTIATE_TEST_SUITE_P(Scenes, ExactShadowScene,
                         ::testing::Values("default", "alley_thick", "underwater", "stage", "fence",
                                           "window_shafts", "open_wall"));

}  // namespace
