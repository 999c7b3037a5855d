// Shadow volumes: silhouette side quads, crossings placed in double precision, one shadow ray
// per piece of constant visibility (see shadow_volumes.hpp for the argument).
#include "haze/shadows/shadow_volumes.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <unordered_map>

namespace haze::shadows {

namespace {

// Shells of side quads: the first from the edge to distance R from the light, then each
// `shell_growth` times farther, `shells` in all.
constexpr int shells = 9;
constexpr double shell_growth = 32;
// Relative size below which a triple product counts as zero (the light in a triangle's plane,
// a degenerate triangle) or a plane normal as undefined (the light on an edge's line).
constexpr double degenerate = 1e-12;
// Shadow rays stop this fraction short of the point they test (Embree's single precision).
constexpr double shadow_ray_margin = 1e-6;
// Where in its piece the visibility is tested: away from both ends, and not at the midpoint,
// where symmetric set-ups (a ray touching a shadow's corner halfway) put a boundary point.
constexpr double probe_fraction = 0.41421356237309503;  // √2 − 1

struct PositionKey {
  std::uint64_t x, y, z;
  bool operator==(const PositionKey&) const = default;
};
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::uint64_t h = k.x * 0x9e3779b97f4a7c15ull;
    h ^= k.y + 0x7f4a7c159e3779b9ull + (h << 6) + (h >> 2);
    h ^= k.z + 0x94d049bb133111ebull + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};
PositionKey key_of(Vec3 p) {
  // +0.0 and -0.0 are the same point.
  auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v == 0 ? 0.0 : v); };
  return {bits(p.x), bits(p.y), bits(p.z)};
}

// The boundaries of the current ray, per thread (no allocation once grown).
std::vector<double>& thread_local_bounds() {
  thread_local std::vector<double> bounds;
  return bounds;
}

// Which sides of an edge's plane its triangles cover.
struct EdgeSides {
  bool plus = false, minus = false;
};

}  // namespace

ShadowVolumes::ShadowVolumes(const RayScene& scene, std::span<const TriangleMesh> meshes,
                             Vec3 light)
    : m_scene(scene), m_light(light) {
  // Weld vertices of all meshes by exact position.
  std::unordered_map<PositionKey, std::uint32_t, PositionHash> index_of;
  std::vector<Vec3> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::size_t total = 0;
  for (const auto& m : meshes) total += m.triangles.size();
  index_of.reserve(3 * total);
  triangles.reserve(total);
  for (const auto& m : meshes) {
    if (m.sphere) {
      const Vec3 apex = m.sphere->local(light - m.sphere->centre);
      const double d2 = dot(apex, apex);
      if (d2 > 1) m_cones.push_back({*m.sphere, apex, (-1.0 / std::sqrt(d2)) * apex, 1 - 1 / d2});
    }
    std::vector<std::uint32_t> welded(m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      const auto [it, fresh] =
          index_of.try_emplace(key_of(m.positions[i]), static_cast<std::uint32_t>(points.size()));
      if (fresh) points.push_back(m.positions[i]);
      welded[i] = it->second;
    }
    for (const auto& t : m.triangles)
      if (t[0] < welded.size() && t[1] < welded.size() && t[2] < welded.size())
        triangles.push_back({welded[t[0]], welded[t[1]], welded[t[2]]});
  }
  // The sides of each edge's plane (through the light) its triangles lie on.
  std::unordered_map<std::uint64_t, EdgeSides> sides;
  sides.reserve(3 * triangles.size());
  for (const auto& t : triangles) {
    for (int e = 0; e < 3; ++e) {
      std::uint32_t i = t[e], j = t[(e + 1) % 3];
      const std::uint32_t k = t[(e + 2) % 3];
      if (i == j || i == k || j == k) break;  // a degenerate triangle casts no shadow
      if (i > j) std::swap(i, j);
      const Vec3 a = points[i] - light, b = points[j] - light, c = points[k] - light;
      const double triple = dot(cross(a, b), c);
      if (!(std::abs(triple) > degenerate * length(a) * length(b) * length(c))) break;
      EdgeSides& s = sides[(static_cast<std::uint64_t>(i) << 32) | j];
      (triple > 0 ? s.plus : s.minus) = true;
    }
  }
  // Silhouettes: edges with triangles on one side only.
  double radius = 0;
  for (const Vec3& p : points) radius = std::max(radius, length(p - light));
  const double r0 = 2 * radius + 1e-300;
  TriangleMesh quads, far_quads;
  double inner = r0;  // no far-shell point is closer to the light than this
  for (const auto& [key, s] : sides) {
    if (s.plus == s.minus) continue;
    const Vec3 a = points[key >> 32], b = points[key & 0xffffffffu];
    const Vec3 n = cross(a - light, b - light);
    if (!(length(n) > degenerate * length(a - light) * length(b - light))) continue;
    m_edges.push_back({a, b, n});
    // Ring points along the rays from the light through a and b; each is computed from its
    // own vertex only, so quads of neighbouring edges share them bit for bit (watertight).
    const auto base = static_cast<std::uint32_t>(quads.positions.size());
    for (const Vec3 v : {a, b}) {
      quads.positions.push_back(v);
      const Vec3 w = v - light;
      const double len = length(w);
      double dist = r0;
      for (int k = 0; k < shells; ++k, dist *= shell_growth)
        quads.positions.push_back(light + (dist / len) * w);
    }
    const std::uint32_t stride = shells + 1;  // a's points, then b's
    for (std::uint32_t k = 0; k < static_cast<std::uint32_t>(shells); ++k) {
      const std::uint32_t ak = base + k, ak1 = base + k + 1;
      const std::uint32_t bk = base + stride + k, bk1 = base + stride + k + 1;
      auto& mesh = k == 0 ? quads : far_quads;
      mesh.triangles.push_back({ak, bk, bk1});
      mesh.triangles.push_back({ak, bk1, ak1});
    }
    // The far shells start at the chord between the first ring points, which dips inside
    // the sphere of radius r0 by the edge's angle seen from the light.
    const Vec3 a1 = quads.positions[base + 1] - light, b1 = quads.positions[base + stride + 1] - light;
    const Vec3 chord = b1 - a1;
    const double c2 = dot(chord, chord);
    const double f = c2 > 0 ? std::clamp(-dot(a1, chord) / c2, 0.0, 1.0) : 0.0;
    inner = std::min(inner, length(a1 + f * chord));
  }
  far_quads.positions = quads.positions;
  m_inner_radius = inner * (1 - 1e-6);
  m_quads = RayScene(std::span<const TriangleMesh>(&quads, 1), true);
  m_far_quads = RayScene(std::span<const TriangleMesh>(&far_quads, 1), true);
}

ShadowVolumes::~ShadowVolumes() = default;
ShadowVolumes::ShadowVolumes(ShadowVolumes&&) noexcept = default;

void ShadowVolumes::lit_intervals(const Ray& ray, double t_max, std::vector<Interval>& out,
                                  std::vector<RayScene::Crossing>& scratch) const {
  out.clear();
  if (!(t_max > 0)) return;
  // Boundaries b_0 = 0 < crossings with side quads (placed on the exact planes) < t_max.
  scratch.clear();
  std::size_t near_count = 0;
  if (!m_edges.empty()) {
    m_quads.all_crossings(ray, 0, t_max, scratch);
    near_count = scratch.size();
    double lo[2], hi[2];
    far_ranges(ray, t_max, lo, hi);
    for (int k = 0; k < 2; ++k)
      if (hi[k] >= lo[k]) m_far_quads.all_crossings(ray, lo[k], hi[k], scratch);
  }
  classify(ray, t_max, scratch, near_count, out);
}

void ShadowVolumes::far_ranges(const Ray& ray, double t_max, double lo[2], double hi[2]) const {
  lo[0] = lo[1] = 0;
  hi[0] = t_max;
  hi[1] = -1;
  const Vec3 w = m_light - ray.origin;
  const double x_h = dot(w, ray.dir);
  const double h2 = std::max(0.0, dot(w, w) - x_h * x_h);
  const double r2 = m_inner_radius * m_inner_radius;
  if (h2 >= r2) return;  // the line misses the ball: all of [0, t_max]
  const double half = std::sqrt(r2 - h2);
  const double enter = x_h - half, leave = x_h + half;
  hi[0] = enter > 0 ? std::min(enter, t_max) : -1.0;
  if (leave < t_max) {
    lo[1] = std::max(leave, 0.0);
    hi[1] = t_max;
  }
}

void ShadowVolumes::lit_intervals_packet(const Ray* rays, const double* t_max, int n,
                                         std::vector<Interval>* const* outs,
                                         std::vector<RayScene::Crossing>* scratch) const {
  constexpr int packet = RayScene::packet_size;
  n = std::min(n, packet);
  std::vector<RayScene::Crossing>* lanes[packet];
  double t_lo[packet], t_hi[packet], t_lo2[packet], t_hi2[packet];
  std::size_t near_count[packet];
  bool any = false;
  for (int i = 0; i < n; ++i) {
    scratch[i].clear();
    lanes[i] = &scratch[i];
    t_lo[i] = 0;
    // Lanes with nothing to enumerate are switched off (t_max < t_min).
    t_hi[i] = t_max[i] > 0 && !m_edges.empty() ? t_max[i] : -1.0;
    any = any || t_hi[i] >= 0;
  }
  if (any) m_quads.all_crossings_packet(rays, t_lo, t_hi, n, lanes);
  // The far shells on each ray's (at most two) far ranges, one packet per range.
  bool any1 = false, any2 = false;
  for (int i = 0; i < n; ++i) {
    near_count[i] = scratch[i].size();
    t_lo2[i] = 0;
    t_hi2[i] = -1;
    if (!(t_hi[i] >= 0)) continue;
    double lo[2], hi[2];
    far_ranges(rays[i], t_max[i], lo, hi);
    t_lo[i] = lo[0];
    t_hi[i] = hi[0];
    t_lo2[i] = lo[1];
    t_hi2[i] = hi[1];
    any1 = any1 || t_hi[i] >= t_lo[i];
    any2 = any2 || t_hi2[i] >= t_lo2[i];
  }
  if (any1) m_far_quads.all_crossings_packet(rays, t_lo, t_hi, n, lanes);
  if (any2) m_far_quads.all_crossings_packet(rays, t_lo2, t_hi2, n, lanes);
  classify_packet(rays, t_max, n, scratch, near_count, outs);
}

void ShadowVolumes::boundaries(const Ray& ray, double t_max,
                               const std::vector<RayScene::Crossing>& crossings,
                               std::size_t near_count, std::vector<double>& bounds) const {
  bounds.assign(1, 0.0);
  for (std::size_t ci = 0; ci < crossings.size(); ++ci) {
    const auto& c = crossings[ci];
    const Edge& e = m_edges[ci < near_count ? c.triangle / 2 : c.triangle / (2 * (shells - 1))];
    const double along = dot(ray.dir, e.normal);
    double t = c.t;
    if (std::abs(along) > degenerate * length(e.normal)) t = dot(e.a - ray.origin, e.normal) / along;
    if (t > 0 && t < t_max) bounds.push_back(t);
  }
  cone_crossings(ray, t_max, bounds);
  std::sort(bounds.begin() + 1, bounds.end());
  bounds.erase(std::unique(bounds.begin(), bounds.end()), bounds.end());
  bounds.push_back(t_max);
}

void ShadowVolumes::cone_crossings(const Ray& ray, double t_max, std::vector<double>& bounds) const {
  for (const Cone& k : m_cones) {
    // p(t) = p + t·v from the apex, in the unit sphere's coordinates; on the cone
    // (p(t)·a)² = cos²α |p(t)|²: qa t² + 2 qb t + qc = 0, on the forward nappe where p(t)·a > 0.
    const Vec3 p = k.sphere.local(ray.origin - k.sphere.centre) - k.apex, v = k.sphere.local(ray.dir);
    const double pa = dot(p, k.axis), va = dot(v, k.axis);
    const double qa = va * va - k.cos2 * dot(v, v), qb = pa * va - k.cos2 * dot(p, v),
                 qc = pa * pa - k.cos2 * dot(p, p);
    double roots[2];
    int count = 0;
    const double disc = qb * qb - qa * qc;
    if (std::abs(qa) <= degenerate * (va * va + k.cos2 * dot(v, v))) {
      // The ray parallel to a generator: one crossing, 2 qb t + qc = 0.
      if (qb != 0) roots[count++] = -qc / (2 * qb);
    } else if (disc >= 0) {
      const double q = -(qb + std::copysign(std::sqrt(disc), qb));
      if (q != 0) {
        roots[count++] = q / qa;
        roots[count++] = qc / q;
      } else {
        roots[count++] = 0;
      }
    }
    for (int i = 0; i < count; ++i) {
      const double t = roots[i];
      if (t > 0 && t < t_max && pa + t * va > 0) bounds.push_back(t);
    }
  }
}

void ShadowVolumes::probe(const Ray& ray, double t0, double t1, Vec3& dir, double& t_far) const {
  if (std::isinf(t1)) {
    // [t0, ∞): the limit of the light→x(t) direction is the ray's own direction.
    dir = ray.dir;
    t_far = std::numeric_limits<double>::infinity();
    return;
  }
  const Vec3 q = ray.origin + (t0 + probe_fraction * (t1 - t0)) * ray.dir - m_light;
  const double d = length(q);
  dir = d > 0 ? (1.0 / d) * q : ray.dir;
  t_far = d > 0 ? d * (1 - shadow_ray_margin) : 0.0;
}

namespace {
// A growable bool array (std::vector<bool> has no bool* to hand to occluded_packet).
struct Flags {
  std::unique_ptr<bool[]> data;
  std::size_t capacity = 0;
  bool* get(std::size_t n) {
    if (n > capacity) {
      capacity = std::max(n, 2 * capacity);
      data = std::make_unique<bool[]>(capacity);
    }
    return data.get();
  }
};

// Appends the lit pieces [bounds[j], bounds[j+1]] (blocked[j] false) to out, merging touching ones.
void append_lit(const std::vector<double>& bounds, const bool* blocked, std::vector<Interval>& out) {
  for (std::size_t j = 0; j + 1 < bounds.size(); ++j) {
    if (blocked[j]) continue;
    const double t0 = bounds[j], t1 = bounds[j + 1];
    if (!out.empty() && out.back().t1 == t0)
      out.back().t1 = t1;
    else if (t1 > t0)
      out.push_back({t0, t1});
  }
}
}  // namespace

void ShadowVolumes::classify(const Ray& ray, double t_max,
                             const std::vector<RayScene::Crossing>& crossings,
                             std::size_t near_count, std::vector<Interval>& out) const {
  out.clear();
  std::vector<double>& bounds = thread_local_bounds();
  boundaries(ray, t_max, crossings, near_count, bounds);
  // The pieces [b_i, b_{i+1}], one shadow ray each, up to 16 per packet.
  const std::size_t pieces = bounds.size() - 1;
  thread_local Flags flags;
  bool* blocked = flags.get(pieces);
  constexpr int packet = RayScene::packet_size;
  Vec3 dirs[packet];
  double t_far[packet];
  for (std::size_t base = 0; base < pieces; base += packet) {
    const int n = static_cast<int>(std::min<std::size_t>(packet, pieces - base));
    for (int j = 0; j < n; ++j) probe(ray, bounds[base + j], bounds[base + j + 1], dirs[j], t_far[j]);
    m_scene.occluded_packet(m_light, dirs, t_far, n, blocked + base);
  }
  append_lit(bounds, blocked, out);
}

void ShadowVolumes::classify_packet(const Ray* rays, const double* t_max, int n,
                                    std::vector<RayScene::Crossing>* crossings,
                                    const std::size_t* near_count,
                                    std::vector<Interval>* const* outs) const {
  // Every ray's pieces, then their shadow rays (all from the light) in packets of 16 across
  // the rays, then each ray's lit intervals.
  constexpr int packet = RayScene::packet_size;
  thread_local std::vector<double> bounds[packet];
  thread_local std::vector<Vec3> dirs;
  thread_local std::vector<double> t_far;
  thread_local Flags flags;
  std::size_t first[packet + 1];
  std::size_t total = 0;
  for (int i = 0; i < n; ++i) {
    first[i] = total;
    outs[i]->clear();
    if (!(t_max[i] > 0)) {
      bounds[i].clear();
      continue;
    }
    boundaries(rays[i], t_max[i], crossings[i], near_count[i], bounds[i]);
    total += bounds[i].size() - 1;
  }
  first[n] = total;
  dirs.resize(total);
  t_far.resize(total);
  bool* blocked = flags.get(total);
  for (int i = 0; i < n; ++i)
    for (std::size_t j = 0; j + 1 < bounds[i].size(); ++j)
      probe(rays[i], bounds[i][j], bounds[i][j + 1], dirs[first[i] + j], t_far[first[i] + j]);
  for (std::size_t base = 0; base < total; base += packet) {
    const int m = static_cast<int>(std::min<std::size_t>(packet, total - base));
    m_scene.occluded_packet(m_light, dirs.data() + base, t_far.data() + base, m, blocked + base);
  }
  for (int i = 0; i < n; ++i)
    if (!bounds[i].empty()) append_lit(bounds[i], blocked + first[i], *outs[i]);
}

}  // namespace haze::shadows
