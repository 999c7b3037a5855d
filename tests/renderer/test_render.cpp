// The integrator against analytic answers; crops, threads and the Monte Carlo reference.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "haze/renderer/methods.hpp"
#include "haze/renderer/render.hpp"

namespace {

using namespace haze::renderer;
using haze::shadows::Interval;
using haze::shadows::Ray;

constexpr double pi = std::numbers::pi;

Scene parse(const std::string& text) { return parse_scene(text, "t.toml", "."); }

// σt → 0 with an isotropic light and no surfaces: A = ∫_0^∞ dt / d² = (π/2 - atan(-x_h/h))/h,
// so L = σs·I/(4π h)·(π/2 + atan(x_h/h)) (conventions §1 with e^{-σt(...)} = 1).
TEST(Render, IsotropicLightInVacuumIsAnArctangent) {
  const double sigma = 1e-10;
  const Scene scene = parse(R"(
[camera]
position = [0, 0, 5]
look_at = [0, 0, 0]
resolution = [12, 8]
vfov = 60
[medium]
sigma_s = 1e-10
sigma_a = 0
[[light]]
position = [1, 0.5, 0]
intensity = [2, 3, 4]
)");
  for (const char* method : {"closed-form", "raymarch-angle:16"}) {
    RenderOptions opt;
    opt.method = method;
    opt.shadows = "none";
    const Frame f = render(scene, opt);
    const Integrator integ(scene, "raymarch-angle:1", "none");
    double worst = 0;
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 12; ++x) {
        const Ray r = integ.camera_ray(x + 0.5, y + 0.5);
        const haze::Vec3 w = scene.lights[0].position - r.origin;
        const double x_h = haze::dot(w, r.dir);
        const double h = haze::length(w - x_h * r.dir);
        const double a = (pi / 2 + std::atan(x_h / h)) / (4 * pi * h);
        for (int c = 0; c < 3; ++c) {
          const double expected = sigma * scene.lights[0].intensity[c] * a;
          worst = std::max(worst, std::abs(f.at(x, y, c) - expected) / expected);
          EXPECT_EQ(f.at(x, y, c), f.at(x, y, 3 + c));  // all of it is medium radiance
        }
        EXPECT_EQ(f.at(x, y, 6), 0);  // background black
        EXPECT_TRUE(std::isinf(f.at(x, y, 9)));
        EXPECT_EQ(f.at(x, y, 10), 1);  // one lit interval
      }
    // float output: ~1e-7 relative.
    EXPECT_LT(worst, 1e-6) << method;
  }
}

// The surface term (paper eq. 8) of a ground plane under a light, seen straight down.
TEST(Render, LambertianSurfaceTermWithAttenuation) {
  const Scene scene = parse(R"(
[camera]
position = [0, 10, 0]
look_at = [0, 0, 0]
up = [0, 0, -1]
resolution = [5, 5]
vfov = 20
[medium]
sigma_s = [0.01, 0.02, 0.03]
sigma_a = [0.0, 0.01, 0.02]
[[light]]
position = [1, 4, 0]
intensity = 100
axis = [0, -1, 0]
distribution = {spot = 2}
[[object]]
shape = "plane"
size = 50
albedo = [0.5, 0.6, 0.7]
)");
  RenderOptions opt;
  opt.method = "closed-form";
  const Frame f = render(scene, opt);
  // Centre pixel: the ray hits (0, 0, 0) at t = 10; light at distance √17.
  const double d = std::sqrt(17.0), cos_i = 4 / d, D = cos_i * cos_i;
  const double albedo[3] = {0.5, 0.6, 0.7}, sigma_t[3] = {0.01, 0.03, 0.05};
  for (int c = 0; c < 3; ++c) {
    const double expected = std::exp(-sigma_t[c] * 10) * albedo[c] / pi * cos_i * 100 * D *
                            std::exp(-sigma_t[c] * d) / (d * d);
    EXPECT_NEAR(f.at(2, 2, 6 + c), expected, 1e-6 * expected) << c;
    EXPECT_GT(f.at(2, 2, 3 + c), 0);
  }
  EXPECT_NEAR(f.at(2, 2, 9), 10, 1e-5);
}

TEST(Render, BackgroundIsSeenOnlyThroughAClearMedium) {
  Scene scene = parse("background = [1, 2, 3]\n[camera]\nresolution = [4, 4]\n"
                      "[medium]\nsigma_s = [0, 0, 0.1]\n");
  RenderOptions opt;
  opt.method = "closed-form";
  const Frame f = render(scene, opt);
  EXPECT_EQ(f.at(1, 1, 0), 1);
  EXPECT_EQ(f.at(1, 1, 1), 2);
  EXPECT_EQ(f.at(1, 1, 2), 0);
}

const char* shadow_scene = R"(
[camera]
position = [0, 3, 12]
look_at = [0, 1, 0]
resolution = [40, 30]
[medium]
sigma_s = [0.05, 0.08, 0.12]
sigma_a = 0.02
phase = "rayleigh"
[[light]]
position = [0, 5, 0]
intensity = [20, 15, 10]
axis = [0, -1, 0]
distribution = {spot = 4}
[[light]]
position = [3, 2, 2]
intensity = 5
[[object]]
shape = "plane"
size = 20
[[object]]
shape = "box"
size = [1, 2, 1]
translate = [0.5, 1, 0]
rotate = [0, 30, 0]
[[object]]
shape = "sphere"
radius = 0.7
translate = [-1.5, 2.5, 0.5]
segments = 24
)";

TEST(Render, CropReproducesTheFullFrameExactly) {
  const Scene scene = parse(shadow_scene);
  RenderOptions opt;
  opt.method = "closed-form";
  opt.spp = 4;
  const Frame full = render(scene, opt);
  opt.has_crop = true;
  opt.crop = {7, 23, 5, 19};
  opt.threads = 1;
  const Frame part = render(scene, opt);
  ASSERT_EQ(part.window.width(), 16);
  ASSERT_EQ(part.channels.size(), full.channels.size());
  for (int y = 0; y < part.window.height(); ++y)
    for (int x = 0; x < part.window.width(); ++x)
      for (std::size_t c = 0; c < full.channels.size(); ++c)
        ASSERT_EQ(part.at(x, y, static_cast<int>(c)), full.at(x + 7, y + 5, static_cast<int>(c)));
  opt.crop = {30, 41, 0, 2};
  EXPECT_THROW(render(scene, opt), std::invalid_argument);
}

TEST(Render, ThreadCountDoesNotChangeTheImage) {
  const Scene scene = parse(shadow_scene);
  for (const char* method : {"closed-form", "mc"}) {
    RenderOptions opt;
    opt.method = method;
    opt.spp = 2;
    opt.seed = 7;
    opt.threads = 1;
    const Frame a = render(scene, opt);
    opt.threads = 2;
    const Frame b = render(scene, opt);
    EXPECT_EQ(a.pixels, b.pixels) << method;
  }
}

TEST(Render, ShadowedMediumIsDarkerAndIntervalsAreCounted) {
  const Scene scene = parse(shadow_scene);
  RenderOptions opt;
  opt.method = "closed-form";
  opt.shadows = "none";
  const Frame lit = render(scene, opt);
  opt.shadows = "sampled:32";
  const Frame shadowed = render(scene, opt);
  double sum_lit = 0, sum_shadowed = 0, max_intervals = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      EXPECT_LE(shadowed.at(x, y, 3), lit.at(x, y, 3) * (1 + 1e-6) + 1e-12);
      sum_lit += lit.at(x, y, 3);
      sum_shadowed += shadowed.at(x, y, 3);
      max_intervals = std::max<double>(max_intervals, shadowed.at(x, y, 10));
    }
  EXPECT_LT(sum_shadowed, 0.995 * sum_lit);
  EXPECT_GE(max_intervals, 3);
}

// Monte Carlo against the closed form on the same camera rays (pixel centres): per 5×5
// block and channel, the mean difference is within 4 standard errors of the MC mean.
TEST(Render, MonteCarloAgreesWithTheClosedForm) {
  const Scene scene = parse(shadow_scene);
  const Integrator cf(scene, "closed-form", "sampled:64");
  const Integrator mc(scene, "mc", "none");
  TraceState state = cf.make_state();
  std::mt19937_64 rng(11);
  const int n = 256, w = 40, h = 30;
  std::vector<double> diff(w * h * 3), var(w * h * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Ray ray = cf.camera_ray(x + 0.5, y + 0.5);
      const Rgb exact = cf.trace(ray, state).radiance();
      double s[3] = {}, s2[3] = {};
      for (int k = 0; k < n; ++k) {
        const Rgb l = mc.trace_mc(ray, rng).radiance();
        for (int c = 0; c < 3; ++c) s[c] += l[c], s2[c] += l[c] * l[c];
      }
      for (int c = 0; c < 3; ++c) {
        const double mean = s[c] / n;
        diff[(y * w + x) * 3 + c] = mean - exact[c];
        var[(y * w + x) * 3 + c] = (s2[c] / n - mean * mean) / (n - 1);
      }
    }
  int blocks = 0, outside = 0;
  for (int by = 0; by < h; by += 5)
    for (int bx = 0; bx < w; bx += 5)
      for (int c = 0; c < 3; ++c) {
        double d = 0, v = 0;
        for (int y = by; y < by + 5; ++y)
          for (int x = bx; x < bx + 5; ++x) d += diff[(y * w + x) * 3 + c], v += var[(y * w + x) * 3 + c];
        ++blocks;
        if (std::abs(d) > 4 * std::sqrt(v) + 1e-9) {
          ++outside;
          ADD_FAILURE() << "block " << bx << "," << by << " channel " << c << ": difference " << d
                        << ", 4 standard errors " << 4 * std::sqrt(v);
        }
      }
  EXPECT_EQ(outside, 0) << "of " << blocks;
}

// Sampled shadows against a sphere whose shadow boundary on the ray is known analytically:
// x(t) is shadowed where the angle between x - L and C - L is below asin(r/|C - L|).
TEST(Shadows, SampledMatchesTheAnalyticShadowOfASphere) {
  const haze::Vec3 light{0, 10, 0}, centre{0, 5, 0};
  const double r = 1;
  const int segments = 512;
  auto mesh = detail::sphere_mesh(r, segments);
  for (auto& p : mesh.positions) p = p + centre;
  const haze::shadows::RayScene scene(std::span<const haze::shadows::TriangleMesh>(&mesh, 1));
  const auto sampled = haze::shadows::make_shadow_method("sampled:64", scene);
  // Boundaries for a sphere of radius rr: roots of (p·a + t v·a)² = cos²α |p + t v|².
  const auto boundaries = [&](const Ray& ray, double rr) {
    const auto a = haze::normalized(centre - light);
    const double c2 = 1 - std::pow(rr / haze::length(centre - light), 2);
    const auto p = ray.origin - light;
    const double pa = dot(p, a), va = dot(ray.dir, a);
    const double qa = va * va - c2, qb = 2 * (pa * va - c2 * dot(p, ray.dir)),
                 qc = pa * pa - c2 * dot(p, p);
    const double disc = std::sqrt(qb * qb - 4 * qa * qc);
    double t0 = (-qb - disc) / (2 * qa), t1 = (-qb + disc) / (2 * qa);
    if (t0 > t1) std::swap(t0, t1);
    return std::pair{t0, t1};
  };
  // The tessellation lies between the sphere and a sphere shrunk by the sagitta.
  const double r_inner = r * std::cos(pi / segments) * std::cos(pi / segments);
  for (double z : {0.0, 0.3, 0.7, 1.2}) {
    const Ray ray{{-10, 0, z}, {1, 0, 0}};
    std::vector<Interval> out;
    sampled->lit_intervals(ray, light, 30, out);
    const auto [a0, a1] = boundaries(ray, r);
    const auto [b0, b1] = boundaries(ray, r_inner);
    ASSERT_EQ(out.size(), 2u) << z;
    EXPECT_EQ(out[0].t0, 0);
    EXPECT_EQ(out[1].t1, 30);
    // Shrinking the sphere moves the boundaries inwards: a0 ≤ boundary ≤ b0, b1 ≤ … ≤ a1.
    EXPECT_GE(out[0].t1, a0 - 1e-4) << z;
    EXPECT_LE(out[0].t1, b0 + 1e-4) << z;
    EXPECT_GE(out[1].t0, b1 - 1e-4) << z;
    EXPECT_LE(out[1].t0, a1 + 1e-4) << z;
  }
  // A ray beside the shadow is lit throughout.
  std::vector<Interval> out;
  sampled->lit_intervals(Ray{{-10, 0, 3}, {1, 0, 0}}, light, 30, out);
  ASSERT_EQ(out.size(), 1u);
}

TEST(Methods, AirlightMethodsByNameAndNamesAreChecked) {
  const auto g = haze::airlight::ray_light_geometry({0, 0, 0}, {1, 0, 0}, {2, 1, 0}, {0, -1, 0});
  const auto phase = haze::airlight::phase::rayleigh();
  const auto dist = haze::airlight::distribution::spot(8);
  auto coarse = make_segment_method("raymarch-angle:64");
  auto fine = make_segment_method("raymarch-angle:4096");
  EXPECT_EQ(fine->name(), "raymarch-angle:4096");
  coarse->prepare(g, phase, dist);
  fine->prepare(g, phase, dist);
  const double a = coarse->evaluate(0.3, 0, 10), b = fine->evaluate(0.3, 0, 10);
  EXPECT_NEAR(a, b, 1e-3 * b);
  EXPECT_THROW(make_segment_method("raymarch:0"), std::invalid_argument);
  EXPECT_THROW(make_segment_method("nope"), std::invalid_argument);
  EXPECT_THROW(Integrator(parse(""), "nope", "none"), std::invalid_argument);
  EXPECT_THROW(Integrator(parse(""), "mc", "exact:3"), std::invalid_argument);
}

}  // namespace
