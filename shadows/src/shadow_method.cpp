// The shadow methods: none, sampled:N and exact.
#include "haze/shadows/shadow_method.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <mutex>
#include <stdexcept>

#include "haze/shadows/shadow_volumes.hpp"

namespace haze::shadows {

namespace {

class NoShadows final : public ShadowMethod {
 public:
  std::string name() const override { return "none"; }
  void lit_intervals(const Ray&, Vec3, double t_max, std::vector<Interval>& out) const override {
    out.clear();
    if (t_max > 0) out.push_back({0, t_max});
  }
};

// Visibility sampled at N points evenly spaced in the angle φ seen from the light, with
// t(φ) = x_h + h·tan φ; boundaries refined by bisection in φ.
class SampledShadows final : public ShadowMethod {
 public:
  SampledShadows(const RayScene& scene, int samples) : m_scene(scene), m_samples(samples) {}

  std::string name() const override { return "sampled:" + std::to_string(m_samples); }

  void lit_intervals(const Ray& ray, Vec3 light, double t_max,
                     std::vector<Interval>& out) const override {
    out.clear();
    if (!(t_max > 0)) return;
    // Nothing can cast a shadow.
    if (m_scene.triangle_count() == 0) {
      out.push_back({0, t_max});
      return;
    }
    // Foot of the perpendicular from the light and the distance to the line (paper Table 1).
    const Vec3 w = light - ray.origin;
    const double x_h = haze::dot(w, ray.dir);
    const double h_true = haze::length(w - x_h * ray.dir);
    // A light on (or very near) the line: any positive h gives a valid monotone map t(φ);
    // a floor keeps the samples from crowding at the light.
    const double scale = std::max(haze::length(w), std::isinf(t_max) ? 1.0 : t_max);
    const double h = std::max(h_true, 1e-3 * scale);
    const double phi0 = std::atan2(-x_h, h);
    const double phi1 = std::isinf(t_max) ? std::numbers::pi / 2 : std::atan2(t_max - x_h, h);
    auto t_of = [&](double phi) {
      if (phi >= std::numbers::pi / 2) return t_max;
      return std::clamp(x_h + h * std::tan(phi), 0.0, t_max);
    };
    auto lit = [&](double t) {
      if (std::isinf(t)) return !m_scene.occluded(Ray{light, ray.dir}, RayScene::light_clearance(light));
      return !m_scene.segment_occluded(light, ray.origin + t * ray.dir);
    };
    // Bisection between a (visibility va) and b (the other state): returns the boundary t.
    auto refine = [&](double pa, double pb, bool va) {
      double ta = t_of(pa), tb = t_of(pb);
      for (int it = 0; it < 100; ++it) {
        if (std::abs(tb - ta) <= 1e-7 * std::max(1.0, ta) && !std::isinf(tb)) break;
        if (!(std::abs(pb - pa) > 1e-15)) break;
        const double pm = 0.5 * (pa + pb);
        const double tm = t_of(pm);
        if (lit(tm) == va) {
          pa = pm;
          ta = tm;
        } else {
          pb = pm;
          tb = tm;
        }
      }
      return std::isinf(tb) ? ta : 0.5 * (ta + tb);
    };
    // The N samples in packets of 16 shadow rays from the light; boundaries between
    // neighbours of different visibility refined one ray at a time.
    const int n = m_samples;
    double prev_phi = phi0;
    bool prev_lit = true;
    double start = 0;  // start of the current lit interval when prev_lit
    constexpr int packet = RayScene::packet_size;
    for (int base = 0; base < n; base += packet) {
      const int m = std::min(packet, n - base);
      Vec3 dirs[packet];
      double t_far[packet], phis[packet];
      bool blocked[packet];
      for (int j = 0; j < m; ++j) {
        const int i = base + j;
        phis[j] = i == 0 ? phi0 : i == n - 1 ? phi1 : phi0 + (phi1 - phi0) * i / (n - 1);
        const double t = i == 0 ? 0.0 : t_of(phis[j]);
        if (std::isinf(t)) {
          dirs[j] = ray.dir;
          t_far[j] = t;
          continue;
        }
        // The same test as RayScene::segment_occluded.
        dirs[j] = ray.dir;
        RayScene::shadow_ray(light, ray.origin + t * ray.dir, dirs[j], t_far[j]);
      }
      m_scene.occluded_packet(light, dirs, t_far, m, blocked);
      for (int j = 0; j < m; ++j) {
        const bool now = !blocked[j];
        if (base + j == 0) {
          prev_lit = now;
        } else if (now != prev_lit) {
          const double tb = refine(prev_phi, phis[j], prev_lit);
          if (prev_lit)
            out.push_back({start, tb});
          else
            start = tb;
        }
        prev_phi = phis[j];
        prev_lit = now;
      }
    }
    if (prev_lit) out.push_back({start, t_max});
    std::erase_if(out, [](const Interval& i) { return !(i.t1 > i.t0); });
  }

 private:
  const RayScene& m_scene;
  int m_samples;
};

// Shadow volumes, built once per light: for the lights named at construction up front, for
// any other light position on first use.
class ExactShadows final : public ShadowMethod {
 public:
  ExactShadows(const RayScene& scene, std::span<const TriangleMesh> meshes,
               std::span<const Vec3> lights)
      : m_scene(scene), m_meshes(meshes.begin(), meshes.end()) {
    std::size_t triangles = 0;
    for (const auto& m : meshes) triangles += m.triangles.size();
    if (triangles != scene.triangle_count())
      throw std::invalid_argument("exact shadows need the meshes of the ray-tracing scene (" +
                                  std::to_string(scene.triangle_count()) + " triangles, " +
                                  std::to_string(triangles) + " given)");
    for (const Vec3& l : lights) m_volumes.emplace_back(scene, m_meshes, l);
  }

  std::string name() const override { return "exact"; }

  void lit_intervals(const Ray& ray, Vec3 light, double t_max,
                     std::vector<Interval>& out) const override {
    thread_local std::vector<RayScene::Crossing> scratch;
    volumes_of(light).lit_intervals(ray, t_max, out, scratch);
  }

  void lit_intervals_packet(const Ray* rays, const double* t_max, int n, Vec3 light,
                            std::vector<Interval>* const* outs) const override {
    thread_local std::vector<RayScene::Crossing> scratch[RayScene::packet_size];
    volumes_of(light).lit_intervals_packet(rays, t_max, n, outs, scratch);
  }

 private:
  const ShadowVolumes& volumes_of(Vec3 light) const {
    for (const auto& v : m_volumes)
      if (v.light() == light) return v;
    std::lock_guard lock(m_mutex);
    for (const auto& v : m_extra)
      if (v->light() == light) return *v;
    m_extra.push_back(std::make_unique<ShadowVolumes>(m_scene, m_meshes, light));
    return *m_extra.back();
  }

  const RayScene& m_scene;
  std::vector<TriangleMesh> m_meshes;
  std::vector<ShadowVolumes> m_volumes;
  mutable std::mutex m_mutex;
  mutable std::vector<std::unique_ptr<ShadowVolumes>> m_extra;
};

}  // namespace

std::unique_ptr<ShadowMethod> make_shadow_method(std::string_view name, const RayScene& scene,
                                                 std::span<const TriangleMesh> meshes,
                                                 std::span<const Vec3> lights) {
  if (name == "none") return std::make_unique<NoShadows>();
  if (name == "exact") return std::make_unique<ExactShadows>(scene, meshes, lights);
  constexpr std::string_view prefix = "sampled:";
  if (name.starts_with(prefix)) {
    const std::string_view digits = name.substr(prefix.size());
    int n = 0;
    const auto [p, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), n);
    if (ec == std::errc{} && p == digits.data() + digits.size() && n >= 2 && n <= 1000000)
      return std::make_unique<SampledShadows>(scene, n);
  }
  throw std::invalid_argument("unknown shadow method '" + std::string(name) +
                              "'; expected 'exact', 'none' or 'sampled:N' with N >= 2 (default " +
                              std::string(default_shadow_method) + ")");
}

}  // namespace haze::shadows
