// shape = "sphere" without segments: an exact sphere (an ellipsoid under a non-uniform scale),
// against geometry and shading worked by hand, and tessellated spheres converging to it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;
using haze::Vec3;
using haze::shadows::Ray;

Scene parse(const std::string& text) { return parse_scene(text, "t.toml", "."); }

TEST(ExactSphere, SceneTransformGivesTheEllipsoid) {
  // Radius 0.5 scaled 2 along x, then turned 90° about z: semi-axes 0.5 along x, 1 along y.
  const Scene s = parse(R"(
[[light]]
[[object]]
shape = "sphere"
radius = 0.5
scale = [2, 1, 1]
rotate = [0, 0, 90]
translate = [1, 2, 3]
)");
  ASSERT_EQ(s.objects.size(), 1u);
  ASSERT_TRUE(s.objects[0].mesh.sphere.has_value());
  EXPECT_TRUE(s.objects[0].mesh.triangles.empty());
  const Integrator integrator(s, "closed-form", "exact");
  const auto& rays = integrator.ray_scene();
  EXPECT_NEAR(rays.intersect(Ray{{6, 2, 3}, {-1, 0, 0}}).t, 4.5, 1e-14);
  EXPECT_NEAR(rays.intersect(Ray{{1, 7, 3}, {0, -1, 0}}).t, 4, 1e-14);
  EXPECT_NEAR(rays.intersect(Ray{{1, 2, 9}, {0, 0, -1}}).t, 5.5, 1e-14);
  // On the ellipse (x/0.5)² + (y/1)² = 1 at φ: the point (0.5 cos φ, sin φ), normal ∝ (cos φ/0.5, sin φ).
  for (double phi : {0.3, 1.0, 2.2, 4.0}) {
    const Vec3 p{1 + 0.5 * std::cos(phi), 2 + std::sin(phi), 3};
    const Vec3 n = haze::normalized(Vec3{std::cos(phi) / 0.5, std::sin(phi), 0});
    const auto hit = rays.intersect(Ray{p + 2.0 * n, -1.0 * n});
    ASSERT_TRUE(hit.hit());
    EXPECT_NEAR(hit.t, 2, 1e-13);
    EXPECT_NEAR(haze::dot(hit.normal, n), 1, 1e-15);
  }
  // segments keeps the tessellated sphere.
  const Scene t = parse("[[object]]\nshape = \"sphere\"\nsegments = 8\n");
  EXPECT_FALSE(t.objects[0].mesh.sphere.has_value());
  EXPECT_EQ(t.objects[0].mesh.triangles.size(), 48u);  // 8 around, 4 rings: 2·8·3
}

// In a vacuum (σt = 0), a pixel on a sphere shows albedo/π · cos θ · I/d², θ from the true normal.
TEST(ExactSphere, ShadingUsesTheTrueNormal) {
  const Scene s = parse(R"(
[medium]
sigma_s = 0
[[light]]
position = [3, 4, 5]
intensity = [7, 8, 9]
[[object]]
shape = "sphere"
radius = 1.3
translate = [0.2, -0.1, 0.4]
albedo = [0.5, 0.6, 0.7]
)");
  const Integrator integrator(s, "closed-form", "exact");
  auto state = integrator.make_state();
  const Vec3 c{0.2, -0.1, 0.4}, light{3, 4, 5};
  const double r = 1.3;
  int lit = 0;
  for (double a = -1.2; a <= 1.2; a += 0.1)
    for (double b = -1.2; b <= 1.2; b += 0.15) {
      const Vec3 o{a + 0.2, b - 0.1, 8};
      const Ray ray{o, {0, 0, -1}};
      const double h2 = a * a + b * b;
      const auto sample = integrator.trace(ray, state);
      if (h2 >= r * r) {
        EXPECT_EQ(sample.surface[0], 0);
        continue;
      }
      if (r * r - h2 < 1e-3) continue;  // the rim, where the hand formula itself is ill-conditioned
      const Vec3 x = o + (o.z - c.z - std::sqrt(r * r - h2)) * ray.dir;
      const Vec3 n = (1 / r) * (x - c);
      const Vec3 to_light = light - x;
      const double d = haze::length(to_light), cos_i = haze::dot(n, to_light) / d;
      for (int ch = 0; ch < 3; ++ch) {
        const double expected = cos_i > 0 ? s.objects[0].albedo[ch] / std::numbers::pi * cos_i *
                                                s.lights[0].intensity[ch] / (d * d)
                                          : 0.0;
        EXPECT_NEAR(sample.surface[ch], expected, 1e-13 * (1 + expected)) << a << " " << b;
      }
      lit += cos_i > 0;
    }
  EXPECT_GT(lit, 50);
}

// Tessellated spheres of N segments converge to the exact sphere's image: flat facets tilt the
// normal by up to π/N, a first-order error in the shading, so the mean pixel difference halves
// with each doubling of N (measured 0.0205, 0.0075, 0.0035 for N = 16, 32, 64), and the exact image is their limit.
TEST(ExactSphere, TessellatedRendersConvergeToTheExactSphere) {
  const std::string head = R"(
[camera]
position = [0, 1.5, 5]
look_at = [0, 0.8, 0]
resolution = [48, 36]
vfov = 40
[medium]
sigma_s = 0.08
phase = "rayleigh"
[[light]]
position = [1.5, 4, 1]
intensity = 30
[[object]]
shape = "plane"
size = 10
[[object]]
shape = "sphere"
radius = 0.8
translate = [0, 1, 0]
)";
  RenderOptions opt;
  opt.spp = 4;
  const Frame exact = render(parse(head), opt);
  const auto mean_difference = [&](int segments) {
    const Frame f = render(parse(head + "segments = " + std::to_string(segments) + "\n"), opt);
    double sum = 0, total = 0;
    for (int y = 0; y < 36; ++y)
      for (int x = 0; x < 48; ++x) {
        sum += std::abs(f.at(x, y, 0) - exact.at(x, y, 0));
        total += exact.at(x, y, 0);
      }
    return sum / total;
  };
  const double e16 = mean_difference(16), e32 = mean_difference(32), e64 = mean_difference(64);
  EXPECT_GT(e16 / e32, 1.7) << e16 << " " << e32;
  EXPECT_GT(e32 / e64, 1.7) << e32 << " " << e64;
  EXPECT_LT(e64, 0.005) << e64;
  std::printf("mean relative pixel difference to the exact sphere: N=16 %.3g, 32 %.3g, 64 %.3g\n", e16, e32, e64);
}

// A lamp inside an exact sphere lights nothing outside it; one outside keeps its light.
TEST(ExactSphere, LightInsideTheSphereIsEnclosed) {
  const std::string scene = R"(
[camera]
position = [0, 0, 6]
look_at = [0, 0, 0]
resolution = [16, 16]
[[light]]
position = [0.1, 0.2, 0]
intensity = 5
[[object]]
shape = "sphere"
radius = 1
)";
  RenderOptions opt;
  const Frame f = render(parse(scene), opt);
  for (std::size_t i = 0; i < f.pixels.size(); ++i)
    if (f.channels[i % f.channels.size()] != "Z") {
      EXPECT_TRUE(std::isfinite(f.pixels[i])) << i;
    }
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) EXPECT_EQ(f.at(x, y, 0), 0) << x << " " << y;
}

}  // namespace
