// Exact spheres (TriangleMesh::sphere): intersection and normal against the geometry worked by
// hand, and the shadow-volume partition of view rays against a brute-force visibility test.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "haze/shadows/intervals.hpp"
#include "haze/shadows/ray_scene.hpp"
#include "haze/shadows/shadow_volumes.hpp"

namespace {

using haze::Vec3;
using haze::shadows::Interval;
using haze::shadows::Ray;
using haze::shadows::RayScene;
using haze::shadows::ShadowVolumes;
using haze::shadows::Sphere;
using haze::shadows::TriangleMesh;

TriangleMesh sphere_object(Vec3 centre, double r) {
  TriangleMesh m;
  m.sphere = Sphere{centre, {Vec3{1 / r, 0, 0}, Vec3{0, 1 / r, 0}, Vec3{0, 0, 1 / r}}};
  return m;
}

// An ellipsoid with semi-axes s along the columns of the rotation about z by `angle` radians.
TriangleMesh ellipsoid_object(Vec3 centre, Vec3 s, double angle) {
  const Vec3 e0{std::cos(angle), std::sin(angle), 0}, e1{-std::sin(angle), std::cos(angle), 0}, e2{0, 0, 1};
  TriangleMesh m;
  m.sphere = Sphere{centre, {(1 / s.x) * e0, (1 / s.y) * e1, (1 / s.z) * e2}};
  return m;
}

TEST(Spheres, IntersectionAndNormalAreExact) {
  const Vec3 c{0.3, -0.2, 1.1};
  const double r = 0.7;
  const std::vector<TriangleMesh> objects = {sphere_object(c, r)};
  const RayScene scene(objects);
  EXPECT_EQ(scene.triangle_count(), 0u);
  EXPECT_EQ(scene.sphere_count(), 1u);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 o{4 * u(rng), 4 * u(rng), 4 * u(rng)};
    if (haze::length(o - c) < 1.5 * r) continue;
    // Aim near the sphere so that most rays hit.
    const Vec3 target = c + Vec3{r * u(rng), r * u(rng), r * u(rng)};
    const Ray ray{o, haze::normalized(target - o)};
    // By hand: the foot of the perpendicular from the centre, then back along the chord.
    const double tc = haze::dot(c - o, ray.dir);
    const double h2 = haze::dot(c - o, c - o) - tc * tc;
    const auto hit = scene.intersect(ray);
    const auto packet = [&] {
      haze::shadows::Hit h;
      scene.intersect_packet(&ray, 1, &h);
      return h;
    }();
    if (h2 >= r * r) {
      EXPECT_FALSE(hit.hit()) << i;
      EXPECT_FALSE(packet.hit()) << i;
      continue;
    }
    ++hits;
    const double t = tc - std::sqrt(r * r - h2);
    ASSERT_TRUE(hit.hit()) << i;
    EXPECT_EQ(hit.object, 0u);
    EXPECT_NEAR(hit.t, t, 1e-12 * t) << i;
    const Vec3 n = (1 / r) * (o + t * ray.dir - c);
    EXPECT_NEAR(hit.normal.x, n.x, 1e-12) << i;
    EXPECT_NEAR(hit.normal.y, n.y, 1e-12) << i;
    EXPECT_NEAR(hit.normal.z, n.z, 1e-12) << i;
    EXPECT_EQ(packet.t, hit.t);
    EXPECT_EQ(packet.normal.x, hit.normal.x);
    // A shadow ray through the sphere is blocked, one stopping short of it is not.
    EXPECT_TRUE(scene.occluded(ray, 0, t + 1e-9));
    EXPECT_FALSE(scene.occluded(ray, 0, t * (1 - 1e-9)));
  }
  EXPECT_GT(hits, 500);
}

TEST(Spheres, EllipsoidNormalIsTheGradient) {
  // Semi-axes 2 along (cos 30°, sin 30°, 0), 1 along (−sin 30°, cos 30°, 0), 0.5 along z.
  const double angle = std::numbers::pi / 6;
  const std::vector<TriangleMesh> objects = {ellipsoid_object({0, 0, 0}, {2, 1, 0.5}, angle)};
  const RayScene scene(objects);
  const Vec3 e0{std::cos(angle), std::sin(angle), 0}, e1{-std::sin(angle), std::cos(angle), 0};
  // The point at parameter φ on the ellipse in the z = 0 plane, and its normal ∝ (x/a², y/b²).
  for (double phi : {0.1, 0.7, 1.3, 2.0, 2.9, 4.0, 5.5}) {
    const Vec3 p = (2 * std::cos(phi)) * e0 + std::sin(phi) * e1;
    const Vec3 n = haze::normalized((std::cos(phi) / 2) * e0 + std::sin(phi) * e1);
    const Vec3 o = p + 3.0 * n + Vec3{0, 0, 0};
    const Ray ray{o, -1.0 * n};
    const auto hit = scene.intersect(ray);
    ASSERT_TRUE(hit.hit());
    EXPECT_NEAR(hit.t, 3, 1e-12);
    EXPECT_NEAR(haze::dot(hit.normal, n), 1, 1e-14) << phi;
  }
}

// Visibility of x from the light by hand: the segment light→x misses every ellipsoid, i.e. in
// each one's unit coordinates the segment's closest point to the origin is outside the unit ball.
bool visible(const std::vector<TriangleMesh>& objects, Vec3 light, Vec3 x) {
  for (const auto& m : objects) {
    const Sphere& s = *m.sphere;
    const Vec3 a = s.local(light - s.centre), b = s.local(x - s.centre);
    const Vec3 ab = b - a;
    const double f = std::clamp(-haze::dot(a, ab) / haze::dot(ab, ab), 0.0, 1.0);
    if (haze::length(a + f * ab) < 1) return false;
  }
  return true;
}

TEST(Spheres, ShadowPartitionMatchesBruteForceVisibility) {
  const Vec3 light{0.2, 6, -0.1};
  const std::vector<TriangleMesh> objects = {sphere_object({0, 3, 0}, 1), sphere_object({1.5, 1.5, 0.5}, 0.6),
                                             ellipsoid_object({-2, 2, 1}, {1.5, 0.5, 0.8}, 0.4)};
  const RayScene scene(objects);
  const ShadowVolumes volumes(scene, objects, light);
  EXPECT_EQ(volumes.shadow_cones(), 3u);
  EXPECT_EQ(volumes.silhouette_edges(), 0u);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Interval> out;
  std::vector<RayScene::Crossing> scratch;
  int shadowed_rays = 0, compared = 0;
  for (int i = 0; i < 300; ++i) {
    const Vec3 o{6 * u(rng), 1.5 * u(rng) - 1.5, 6 * u(rng)};
    const Vec3 dir = haze::normalized(Vec3{u(rng), 0.6 * u(rng), u(rng)});
    const Ray ray{o, dir};
    const double t_max = std::min(scene.intersect(ray).t, 25.0);
    volumes.lit_intervals(ray, t_max, out, scratch);
    // Brute force: visibility at 20000 points, each change located by bisection.
    const int n = 20000;
    const auto at = [&](double t) { return visible(objects, light, o + t * dir); };
    std::vector<double> changes;
    bool prev = at(0);
    const bool first = prev;
    for (int k = 1; k <= n; ++k) {
      const double t = t_max * k / n;
      const bool now = at(t);
      if (now == prev) continue;
      double lo = t_max * (k - 1) / n, hi = t;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        (at(mid) == prev ? lo : hi) = mid;
      }
      changes.push_back(0.5 * (lo + hi));
      prev = now;
    }
    // The lit intervals' inner ends are exactly the changes.
    std::vector<double> ends;
    for (const Interval& iv : out) {
      if (iv.t0 != 0) ends.push_back(iv.t0);
      if (iv.t1 != t_max) ends.push_back(iv.t1);
    }
    ASSERT_EQ(ends.size(), changes.size()) << "ray " << i;
    for (std::size_t k = 0; k < ends.size(); ++k) {
      EXPECT_NEAR(ends[k], changes[k], 1e-9) << "ray " << i << " change " << k;
      ++compared;
    }
    // And the first piece is lit exactly when the ray starts in light.
    EXPECT_EQ(!out.empty() && out.front().t0 == 0, first) << "ray " << i;
    if (!changes.empty() || !first) ++shadowed_rays;
    // The packet form gives the same partition.
    std::vector<Interval> packet_out;
    std::vector<Interval>* outs[1] = {&packet_out};
    volumes.lit_intervals_packet(&ray, &t_max, 1, outs, &scratch);
    ASSERT_EQ(packet_out.size(), out.size()) << "ray " << i;
    for (std::size_t k = 0; k < out.size(); ++k) EXPECT_EQ(packet_out[k].t0, out[k].t0);
  }
  // The rays do cross shadows.
  EXPECT_GT(shadowed_rays, 60);
  EXPECT_GT(compared, 100);
}

TEST(Spheres, LightInsideASphereShadowsEverythingOutside) {
  const Vec3 light{0, 0.2, 0};
  const std::vector<TriangleMesh> objects = {sphere_object({0, 0, 0}, 1)};
  const RayScene scene(objects);
  const ShadowVolumes volumes(scene, objects, light);
  EXPECT_EQ(volumes.shadow_cones(), 0u);
  std::vector<Interval> out;
  std::vector<RayScene::Crossing> scratch;
  volumes.lit_intervals(Ray{{-5, 3, 0}, {1, 0, 0}}, 10, out, scratch);
  EXPECT_TRUE(out.empty());
  // Inside, everything is lit.
  volumes.lit_intervals(Ray{{-0.5, 0, 0}, {1, 0, 0}}, 1.5, out, scratch);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].t1, 1.5);
}

}  // namespace
