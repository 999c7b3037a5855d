// Exact shadows against an independent analytic reference: the shadow of a box on a line.
//
// A point P = o + t·d is shadowed by a box B when L + s(P − L) ∈ B for some s ∈ [0, 1].
// With u = s·t the condition is linear in (s, u): lo ≤ L + s(o − L) + u·d ≤ hi, 0 ≤ s ≤ 1.
// The shadowed t are the values u/s over that convex polygon, so the shadow of one box on
// the line is the interval between the smallest and largest u/s at the polygon's vertices
// (unbounded where the polygon reaches s = 0). The polygon is clipped in double precision
// from a large square; nothing here shares code with the shadow-volume implementation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "haze/shadows/shadow_method.hpp"
#include "haze/shadows/shadow_volumes.hpp"

namespace {

using haze::shadows::Interval;
using haze::shadows::Ray;
using haze::shadows::RayScene;
using haze::shadows::TriangleMesh;
using haze::Vec3;

constexpr double inf = std::numeric_limits<double>::infinity();

struct Box {
  Vec3 lo, hi;
};

double component(Vec3 v, int i) { return i == 0 ? v.x : i == 1 ? v.y : v.z; }

// The t-interval of the line o + t·d shadowed by the box from the light L, or an empty one
// (t0 > t1) when the line misses the shadow. Unclipped to [0, t_max].
Interval box_shadow(const Box& b, Vec3 light, const Ray& ray) {
  // Polygon in (s, u), clipped by a·s + c·u ≤ e for each constraint. |u| ≤ |B − L| + |o − L|
  // for any point of the box, far below `big` in these tests; a small start square keeps the
  // clipped vertices accurate to rounding.
  using P = std::pair<double, double>;
  const double big = 1e3;
  std::vector<P> poly = {{0, -big}, {1, -big}, {1, big}, {0, big}};
  auto clip = [&](double a, double c, double e) {
    std::vector<P> out;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const P p = poly[i], q = poly[(i + 1) % poly.size()];
      const double fp = a * p.first + c * p.second - e, fq = a * q.first + c * q.second - e;
      if (fp <= 0) out.push_back(p);
      if ((fp < 0 && fq > 0) || (fp > 0 && fq < 0)) {
        const double w = fp / (fp - fq);
        out.push_back({p.first + w * (q.first - p.first), p.second + w * (q.second - p.second)});
      }
    }
    poly = out;
  };
  for (int i = 0; i < 3; ++i) {
    const double l = component(light, i), w = component(ray.origin - light, i),
                 d = component(ray.dir, i);
    // l + s·w + u·d ≤ hi  and  ≥ lo.
    clip(w, d, component(b.hi, i) - l);
    clip(-w, -d, l - component(b.lo, i));
  }
  if (poly.empty()) return {1, 0};
  double t0 = inf, t1 = -inf;
  for (const P& p : poly) {
    if (p.first <= 1e-300) {
      // s → 0 with u ≠ 0: t unbounded in the sign of u.
      if (p.second > 0) t1 = inf;
      if (p.second < 0) t0 = -inf;
      continue;
    }
    t0 = std::min(t0, p.second / p.first);
    t1 = std::max(t1, p.second / p.first);
  }
  return {t0, t1};
}

// The lit intervals of [0, t_max]: the complement of the union of the boxes' shadows.
std::vector<Interval> reference_lit(const std::vector<Box>& boxes, Vec3 light, const Ray& ray,
                                    double t_max) {
  std::vector<Interval> shade;
  for (const Box& b : boxes) {
    Interval s = box_shadow(b, light, ray);
    s.t0 = std::max(s.t0, 0.0);
    s.t1 = std::min(s.t1, t_max);
    if (s.t1 > s.t0) shade.push_back(s);
  }
  std::sort(shade.begin(), shade.end(), [](auto& a, auto& b) { return a.t0 < b.t0; });
  std::vector<Interval> lit;
  double start = 0;
  for (const auto& s : shade) {
    if (s.t0 > start) lit.push_back({start, s.t0});
    start = std::max(start, s.t1);
  }
  if (t_max > start) lit.push_back({start, t_max});
  return lit;
}

// A closed box of 12 triangles, outward oriented (or with every other triangle flipped, or
// with every triangle on its own three vertices).
enum class Build { shared, flipped, split };
TriangleMesh box_mesh(const Box& b, Build build = Build::shared) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.positions.push_back({i & 1 ? b.hi.x : b.lo.x, i & 2 ? b.hi.y : b.lo.y, i & 4 ? b.hi.z : b.lo.z});
  m.triangles = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                 {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  if (build == Build::flipped)
    for (std::size_t i = 0; i < m.triangles.size(); i += 2) std::swap(m.triangles[i][1], m.triangles[i][2]);
  if (build == Build::split) {
    TriangleMesh s;
    for (const auto& t : m.triangles) {
      const auto n = static_cast<std::uint32_t>(s.positions.size());
      for (int k = 0; k < 3; ++k) s.positions.push_back(m.positions[t[k]]);
      s.triangles.push_back({n, n + 1, n + 2});
    }
    return s;
  }
  return m;
}

struct Occluders {
  std::vector<TriangleMesh> meshes;
  RayScene scene;
  explicit Occluders(std::vector<TriangleMesh> m) : meshes(std::move(m)), scene(meshes) {}
};

// Largest distance between corresponding boundaries, relative to max(1, t); the interval
// counts must agree.
void expect_same(const std::vector<Interval>& got, const std::vector<Interval>& want,
                 double tol, const char* what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    for (auto [g, w] : {std::pair{got[i].t0, want[i].t0}, std::pair{got[i].t1, want[i].t1}}) {
      if (std::isinf(w)) {
        EXPECT_TRUE(std::isinf(g)) << what;
        continue;
      }
      EXPECT_LE(std::abs(g - w), tol * std::max(1.0, std::abs(w))) << what << " interval " << i;
    }
  }
}

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  Vec3 v{n(rng), n(rng), n(rng)};
  return (1.0 / haze::length(v)) * v;
}

TEST(ShadowVolumes, OneBoxMatchesTheAnalyticShadowTo1e9) {
  const Box box{{-0.75, -0.5, 1}, {0.5, 0.625, 2.25}};
  const Vec3 light{0.125, 0.25, 4};
  for (Build build : {Build::shared, Build::flipped, Build::split}) {
    Occluders s({box_mesh(box, build)});
    const haze::shadows::ShadowVolumes volumes(s.scene, s.meshes, light);
    EXPECT_EQ(volumes.silhouette_edges(), 4u)
        << "seen from above its top face the box's silhouette is that face's rim, however it is stored";
    std::mt19937_64 rng(7);
    std::vector<Interval> out;
    std::vector<RayScene::Crossing> scratch;
    int shadowed_rays = 0;
    for (int i = 0; i < 400; ++i) {
      // Rays from around the box towards points below it, so most cross its shadow.
      const Vec3 eye = Vec3{0, 0, -1.5} + 4.0 * random_unit(rng);
      const Vec3 target{std::uniform_real_distribution<>(-2, 2)(rng),
                        std::uniform_real_distribution<>(-2, 2)(rng),
                        std::uniform_real_distribution<>(-3, 0.5)(rng)};
      const Ray ray{eye, haze::normalized(target - eye)};
      const double t_max = i % 3 == 0 ? inf : 12.0;
      const auto want = reference_lit({box}, light, ray, t_max);
      // Rays through the box itself would stop at it; the reference ignores that, so skip.
      if (s.scene.occluded(ray, 0, std::isinf(t_max) ? 1e30 : t_max)) continue;
      volumes.lit_intervals(ray, t_max, out, scratch);
      shadowed_rays += want.size() != 1 || want[0].t0 != 0 || want[0].t1 != t_max;
      expect_same(out, want, 1e-9, "box");
    }
    EXPECT_GT(shadowed_rays, 50) << "the sample must exercise the shadow";
  }
}

TEST(ShadowVolumes, AFenceOfThinSlatsKeepsEveryGap) {
  // Twelve slats 0.01 wide and 1e-4 thick with gaps of 0.004 down to 1.4e-5, lit from above;
  // the view ray runs under them, where each gap casts a thin lit sheet.
  std::vector<Box> slats;
  double x = -1;
  for (int i = 0; i < 12; ++i) {
    slats.push_back({{x, -1, 2}, {x + 0.01, 1, 2.0001}});
    x += 0.01 + 0.004 / std::pow(1.6, i);
  }
  std::vector<TriangleMesh> meshes;
  for (const Box& b : slats) meshes.push_back(box_mesh(b));
  Occluders s(meshes);
  const Vec3 light{-0.9, 0.1, 6};
  const haze::shadows::ShadowVolumes volumes(s.scene, s.meshes, light);
  std::vector<Interval> out;
  std::vector<RayScene::Crossing> scratch;
  for (double y : {-0.3, 0.0, 0.41}) {
    const Ray ray{{-3, y, 0}, haze::normalized(Vec3{1, 0.01, 0.001})};
    const auto want = reference_lit(slats, light, ray, 10);
    volumes.lit_intervals(ray, 10, out, scratch);
    ASSERT_GE(want.size(), 12u) << "every gap is lit on the ray";
    expect_same(out, want, 1e-9, "fence");
    double narrowest = inf;
    for (std::size_t i = 1; i + 1 < want.size(); ++i)
      narrowest = std::min(narrowest, want[i].t1 - want[i].t0);
    EXPECT_LT(narrowest, 1e-5 * 10) << "the test must contain a gap below 1e-5 of the segment";
  }
}

TEST(ShadowVolumes, GrazingRaysThroughSilhouetteVerticesAndEdges) {
  const Box box{{-1, -1, 1}, {1, 1, 2}};
  Occluders s({box_mesh(box)});
  const Vec3 light{0, 0, 4};
  const haze::shadows::ShadowVolumes volumes(s.scene, s.meshes, light);
  std::vector<Interval> out;
  std::vector<RayScene::Crossing> scratch;
  // The silhouette seen from (0, 0, 4) is the top face's rim (z = 2). Rays crossing the
  // shadow's side planes exactly through the extruded corner rays and edges.
  const Vec3 corner{1, 1, 2};
  for (double lambda : {1.5, 2.0, 3.0}) {
    const Vec3 p = light + lambda * (corner - light);  // on the ray from the light through the corner
    // Generic directions (not in a side plane, where visibility on the ray is ambiguous):
    // each touches the shadow only at p, entering and leaving through the corner ray.
    for (Vec3 d : {Vec3{1, 0, 0.3}, Vec3{0, 1, -0.25}, Vec3{1, 1, 0.1}, Vec3{1, -1, 0.3}, Vec3{-1, 1, -0.2}}) {
      d = haze::normalized(d);
      const Ray ray{p - 5.0 * d, d};
      if (s.scene.occluded(ray, 0, 10)) continue;  // touches the box itself
      const auto want = reference_lit({box}, light, ray, 10);
      volumes.lit_intervals(ray, 10, out, scratch);
      // A ray that only touches the shadow at a point may come out as one interval or two
      // split at that point; compare the shadowed length instead of the count then.
      double lit_want = 0, lit_got = 0;
      for (auto& i : want) lit_want += i.t1 - i.t0;
      for (auto& i : out) lit_got += i.t1 - i.t0;
      EXPECT_NEAR(lit_got, lit_want, 1e-9 * 10) << "lambda " << lambda << " d " << d.x << "," << d.y << "," << d.z << " got " << out.size() << " want " << want.size();
    }
  }
  // A ray in the plane of a side (x = 1 extruded: through the light's rays over the edge).
  const Vec3 a{1, -1, 2}, b{1, 1, 2};
  const Vec3 pa = light + 2.0 * (a - light), pb = light + 2.0 * (b - light);
  const Ray in_plane{pa - 1.0 * (pb - pa), haze::normalized(pb - pa)};
  volumes.lit_intervals(in_plane, 20, out, scratch);
  for (const auto& i : out) {
    EXPECT_TRUE(std::isfinite(i.t0) && std::isfinite(i.t1));
    EXPECT_LE(i.t0, i.t1);
  }
}

TEST(ShadowVolumes, EyeInShadowLightInsideAndOccludersBehindTheLight) {
  const Box box{{-1, -1, 1}, {1, 1, 2}};
  Occluders s({box_mesh(box)});
  std::vector<Interval> out;
  std::vector<RayScene::Crossing> scratch;
  {
    // Eye in the box's shadow, looking out of it.
    const Vec3 light{0, 0, 4};
    const haze::shadows::ShadowVolumes v(s.scene, s.meshes, light);
    const Ray ray{{0, 0, -1}, haze::normalized(Vec3{1, 0.2, 0})};
    v.lit_intervals(ray, 30, out, scratch);
    expect_same(out, reference_lit({box}, light, ray, 30), 1e-9, "eye in shadow");
    ASSERT_EQ(out.size(), 1u);
    EXPECT_GT(out[0].t0, 0) << "the ray starts in shadow";
  }
  {
    // Light below the box, the ray above it: the shadow is behind the light's side.
    const Vec3 light{0.2, 0.1, -1};
    const haze::shadows::ShadowVolumes v(s.scene, s.meshes, light);
    const Ray ray{{-8, 0.3, 5}, haze::normalized(Vec3{1, 0, 0.05})};
    v.lit_intervals(ray, 20, out, scratch);
    expect_same(out, reference_lit({box}, light, ray, 20), 1e-9, "occluder between");
    const Ray below{{-8, 0.3, -3}, {1, 0, 0}};
    v.lit_intervals(below, 20, out, scratch);
    ASSERT_EQ(out.size(), 1u) << "nothing behind the light shadows a ray below it";
    EXPECT_EQ(out[0].t0, 0);
    EXPECT_EQ(out[0].t1, 20);
  }
  {
    // Light inside the closed box: a ray inside is lit up to the wall it hits.
    const Vec3 light{0.1, -0.2, 1.5};
    const haze::shadows::ShadowVolumes v(s.scene, s.meshes, light);
    EXPECT_EQ(v.silhouette_edges(), 0u);
    const Ray inside{{-0.5, 0, 1.2}, {1, 0, 0}};
    v.lit_intervals(inside, 1.5, out, scratch);
    ASSERT_EQ(out.size(), 1u);
    EXPECT_EQ(out[0].t1, 1.5);
    const Ray outside{{-5, 0, 5}, {1, 0, 0}};
    v.lit_intervals(outside, 10, out, scratch);
    EXPECT_TRUE(out.empty()) << "everything outside is in the box's shadow";
  }
}

TEST(ShadowVolumes, OpenWallDegenerateTrianglesAndCoplanarTouchingPieces) {
  // A single-sided wall of two triangles, a zero-area triangle and a sliver on its plane, and
  // a second wall touching the first along an edge (coplanar).
  TriangleMesh wall;
  wall.positions = {{-1, 0, 0}, {1, 0, 0}, {1, 0, 2}, {-1, 0, 2}, {0, 0, 1}, {3, 0, 0}, {3, 0, 2}};
  wall.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 4, 2}, {0, 4, 1}, {1, 5, 6}, {1, 6, 2}};
  Occluders s({wall});
  // The same occluder as a box 2e-12 thick (the reference's polygon needs an interior).
  const Box as_box{{-1, -1e-12, 0}, {3, 1e-12, 2}};
  const Vec3 light{0.5, 3, 1.5};
  const haze::shadows::ShadowVolumes v(s.scene, s.meshes, light);
  EXPECT_EQ(v.silhouette_edges(), 8u)
      << "the rim of the combined wall (6 edges) and the sliver's two edges inside it";
  std::vector<Interval> out;
  std::vector<RayScene::Crossing> scratch;
  std::mt19937_64 rng(3);
  for (int i = 0; i < 200; ++i) {
    const Vec3 eye{std::uniform_real_distribution<>(-6, 6)(rng), -4,
                   std::uniform_real_distribution<>(-1, 3)(rng)};
    const Vec3 d = haze::normalized(Vec3{std::uniform_real_distribution<>(-1, 1)(rng), -0.2,
                                                   std::uniform_real_distribution<>(-1, 1)(rng)});
    const Ray ray{eye, d};
    v.lit_intervals(ray, 15, out, scratch);
    expect_same(out, reference_lit({as_box}, light, ray, 15), 1e-9, "wall");
  }
}

TEST(ShadowVolumes, ExactIsTheDefaultAndChecksItsMeshes) {
  EXPECT_EQ(haze::shadows::default_shadow_method, "exact");
  std::vector<TriangleMesh> meshes = {box_mesh({{-1, -1, 1}, {1, 1, 2}})};
  const RayScene scene(meshes);
  EXPECT_THROW(haze::shadows::make_shadow_method("exact", scene), std::invalid_argument);
  const auto exact = haze::shadows::make_shadow_method("exact", scene, meshes);
  EXPECT_EQ(exact->name(), "exact");
  // A light it was not told about is built on first use.
  std::vector<Interval> out;
  const Ray ray{{0, 0, -1}, {1, 0, 0}};
  exact->lit_intervals(ray, {0, 0, 4}, 30, out);
  expect_same(out, reference_lit({{{-1, -1, 1}, {1, 1, 2}}}, {0, 0, 4}, ray, 30), 1e-9, "lazy");
}

}  // namespace
