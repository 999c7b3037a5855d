// Shadow methods against an occluder whose shadow on the view ray is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "haze/shadows/shadow_method.hpp"

namespace {

using haze::shadows::Interval;
using haze::shadows::Ray;
using haze::shadows::RayScene;
using haze::shadows::TriangleMesh;
using haze::Vec3;

constexpr double inf = std::numeric_limits<double>::infinity();

// A square x, z ∈ [-1, 1] in the plane y = 3 (two triangles).
RayScene square_occluder() {
  TriangleMesh m;
  m.positions = {{-1, 3, -1}, {1, 3, -1}, {1, 3, 1}, {-1, 3, 1}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return RayScene(std::span<const TriangleMesh>(&m, 1));
}

// Light at (0, 5, 0), view ray from (-10, 0, 0) along +x: the segment light→x(t) crosses
// y = 3 at 2/5 of the way, at x = 0.4 (t - 10), inside the square for t ∈ [7.5, 12.5].
const Vec3 light{0, 5, 0};
const Ray ray{{-10, 0, 0}, {1, 0, 0}};

TEST(RayScene, IntersectReportsDistanceNormalAndObject) {
  const RayScene scene = square_occluder();
  const auto hit = scene.intersect(Ray{{0.25, 10, 0.5}, {0, -1, 0}});
  ASSERT_TRUE(hit.hit());
  EXPECT_NEAR(hit.t, 7, 1e-6);
  EXPECT_EQ(hit.object, 0u);
  EXPECT_NEAR(std::abs(hit.normal.y), 1, 1e-12);
  EXPECT_FALSE(scene.intersect(Ray{{3, 10, 0}, {0, -1, 0}}).hit());
  EXPECT_TRUE(scene.occluded(Ray{{0, 10, 0}, {0, -1, 0}}));
  EXPECT_FALSE(scene.occluded(Ray{{0, 10, 0}, {0, -1, 0}}, 0, 6.9));
  EXPECT_EQ(scene.triangle_count(), 2u);
}

TEST(RayScene, EmptySceneNeverHits) {
  const RayScene scene;
  EXPECT_FALSE(scene.intersect(ray).hit());
  EXPECT_FALSE(scene.occluded(ray));
}

TEST(ShadowMethods, NoneLightsEverything) {
  const RayScene scene = square_occluder();
  const auto none = haze::shadows::make_shadow_method("none", scene);
  std::vector<Interval> out;
  none->lit_intervals(ray, light, 20, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t0, 0);
  EXPECT_EQ(out[0].t1, 20);
  EXPECT_EQ(none->name(), "none");
}

TEST(ShadowMethods, SampledFindsTheExactBoundariesOfFiniteAndInfiniteRays) {
  const RayScene scene = square_occluder();
  const auto sampled = haze::shadows::make_shadow_method("sampled:16", scene);
  EXPECT_EQ(sampled->name(), "sampled:16");
  for (double t_max : {20.0, inf}) {
    std::vector<Interval> out;
    sampled->lit_intervals(ray, light, t_max, out);
    ASSERT_EQ(out.size(), 2u) << t_max;
    EXPECT_EQ(out[0].t0, 0);
    // Embree intersects in single precision: boundaries are exact to ~1e-6 relative.
    EXPECT_NEAR(out[0].t1, 7.5, 2e-5);
    EXPECT_NEAR(out[1].t0, 12.5, 2e-5);
    EXPECT_EQ(out[1].t1, t_max);
  }
  // A ray that ends inside the shadow.
  std::vector<Interval> out;
  sampled->lit_intervals(ray, light, 10, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_NEAR(out[0].t1, 7.5, 2e-5);
}

TEST(ShadowMethods, SampledWithTooFewPointsMissesAThinShadowButNeverInventsOne) {
  const RayScene scene = square_occluder();
  // Ray far below: the shadow subtends a small angle from the light.
  const Ray low{{-1000, -200, 0}, {1, 0, 0}};
  std::vector<Interval> coarse, fine;
  haze::shadows::make_shadow_method("sampled:2", scene)->lit_intervals(low, light, 2000, coarse);
  haze::shadows::make_shadow_method("sampled:4096", scene)->lit_intervals(low, light, 2000, fine);
  ASSERT_EQ(coarse.size(), 1u);
  EXPECT_EQ(coarse[0].t1, 2000);
  // The segment crosses y = 3 at 2/205 of the way, at x = (2/205)(t - 1000): shadowed for
  // |t - 1000| ≤ 102.5.
  const double f = 2.0 / 205.0, half = 1.0 / f;
  ASSERT_EQ(fine.size(), 2u);
  EXPECT_NEAR(fine[0].t1, 1000 - half, 1e-3);
  EXPECT_NEAR(fine[1].t0, 1000 + half, 1e-3);
}

TEST(ShadowMethods, BadNamesListTheValidForms) {
  const RayScene scene;
  for (const char* bad : {"sampled", "sampled:1", "sampled:x", "exact:2", "sampled:8x"}) {
    try {
      haze::shadows::make_shadow_method(bad, scene);
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                "unknown shadow method '" + std::string(bad) +
                    "'; expected 'exact', 'none' or 'sampled:N' with N >= 2 (default exact)");
    }
  }
}

}  // namespace
