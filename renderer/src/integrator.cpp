// The integrator: camera rays, lit intervals, segment integrals, surface term, Monte Carlo.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <numbers>
#include <stdexcept>

#include "haze/airlight/geometry.hpp"
#include "haze/renderer/methods.hpp"
#include "haze/renderer/partial.hpp"
#include "haze/renderer/render.hpp"
#include "haze/renderer/subpixel.hpp"
#include "trace_state.hpp"

namespace haze::renderer {

namespace al = haze::airlight;
using shadows::Ray;

namespace {

// A radiance as a pixel value: beyond the float range (the eye at a light, where the integral
// diverges and airlight returns a large finite value) it saturates at the largest float.
float to_pixel(double v) {
  return static_cast<float>(std::clamp(v, -double{std::numeric_limits<float>::max()},
                                       double{std::numeric_limits<float>::max()}));
}

// Uniform double in [0, 1) from 53 random bits (the same on every platform).
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1p-53; }

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// The colour channels a light lights in the medium (σs > 0 and I > 0), grouped by their σt:
// group[c] is channel c's index among the distinct values (−1 if it is dark), so channels of
// equal extinction share their segment integrals.
struct ChannelGroups {
  int group[3] = {-1, -1, -1};
  double distinct[3] = {0, 0, 0};
  int count = 0;
  ChannelGroups(const Medium& medium, const PointLight& light) {
    const Rgb sigma_t = medium.sigma_t();
    for (int c = 0; c < 3; ++c) {
      if (!(medium.sigma_s[c] > 0 && light.intensity[c] > 0)) continue;
      for (int k = 0; k < count && group[c] < 0; ++k)
        if (distinct[k] == sigma_t[c]) group[c] = k;
      if (group[c] < 0) distinct[group[c] = count++] = sigma_t[c];
    }
  }
  // Adds σs·I·Σ A to `medium` from the lanes of one ray laid out as (distinct σt) × (its n_iv
  // intervals): a[k·n_iv + j].
  void accumulate(const double* a, std::size_t n_iv, const Medium& m, const PointLight& light,
                  Rgb& medium) const {
    for (int c = 0; c < 3; ++c) {
      if (group[c] < 0) continue;
      double sum = 0;
      for (std::size_t j = 0; j < n_iv; ++j) sum += a[group[c] * n_iv + j];
      medium[c] += m.sigma_s[c] * light.intensity[c] * sum;
    }
  }
};

}  // namespace

Integrator::Integrator(const Scene& scene, const std::string& method, const std::string& shadows)
    : Integrator(scene, std::function<std::unique_ptr<al::SegmentMethod>()>{}, shadows) {
  if (method == "mc") {
    m_mc = true;
  } else {
    make_segment_method(method);  // validates the name now, not in a worker thread
    m_factory = [method] { return make_segment_method(method); };
    m_closed_form = method == "closed-form";
  }
}

Integrator::Integrator(const Scene& scene,
                       std::function<std::unique_ptr<al::SegmentMethod>()> method_factory,
                       const std::string& shadow_name)
    : Integrator(scene, scene_meshes(scene), std::move(method_factory), shadow_name) {}

// The scene's meshes are gathered once, for the ray-tracing scene and the shadow method.
Integrator::Integrator(const Scene& scene, const std::vector<shadows::TriangleMesh>& meshes,
                       std::function<std::unique_ptr<al::SegmentMethod>()> method_factory,
                       const std::string& shadow_name)
    : m_scene(scene), m_rays(meshes), m_factory(std::move(method_factory)) {
  std::vector<Vec3> lights;
  for (const PointLight& l : scene.lights) lights.push_back(l.position);
  m_shadows = shadows::make_shadow_method(shadow_name, m_rays, meshes, lights);
  const Camera& c = scene.camera;
  m_eye = c.position;
  m_forward = haze::normalized(c.look_at - c.position);
  m_right = haze::normalized(haze::cross(m_forward, c.up));
  m_up = haze::cross(m_right, m_forward);
  m_tan_half = std::tan(0.5 * c.vfov * std::numbers::pi / 180);
}

Ray Integrator::camera_ray(double x, double y) const {
  const Camera& c = m_scene.camera;
  const double aspect = static_cast<double>(c.width) / c.height;
  const double sx = (2 * x / c.width - 1) * m_tan_half * aspect;
  const double sy = (1 - 2 * y / c.height) * m_tan_half;
  return Ray{m_eye, haze::normalized(m_forward + sx * m_right + sy * m_up)};
}

TraceState::TraceState() : scratch(std::make_unique<TraceScratch>()) {}
TraceState::~TraceState() = default;
TraceState::TraceState(TraceState&&) noexcept = default;
TraceState& TraceState::operator=(TraceState&&) noexcept = default;
const std::vector<double>& TraceState::lit_fraction() const { return scratch->lit_fraction; }
const std::vector<int>& TraceState::shadow_boundaries() const { return scratch->shadow_boundaries; }
const std::vector<double>& TraceState::packet_lit_fraction() const { return scratch->packet_lit_fraction; }
const std::vector<int>& TraceState::packet_boundaries() const { return scratch->packet_boundaries; }

TraceState Integrator::make_state() const {
  TraceState state;
  TraceScratch& s = *state.scratch;
  if (m_factory) s.method = std::make_unique<al::PiecewiseMethod>(m_factory);
  s.intervals.reserve(64);
  s.lit_fraction.assign(m_scene.lights.size(), 0.0);
  s.shadow_boundaries.assign(m_scene.lights.size(), 0);
  return state;
}

Rgb Integrator::surface_term(const Ray& ray, const shadows::Hit& hit, const char* blocked) const {
  const Rgb sigma_t = m_scene.medium.sigma_t();
  Rgb out{0, 0, 0};
  if (!hit.hit()) {
    // e^{-σt·∞} = 0 unless σt = 0.
    for (int c = 0; c < 3; ++c) out[c] = sigma_t[c] == 0 ? m_scene.background[c] : 0;
    return out;
  }
  const Object& object = m_scene.objects[hit.object];
  const Vec3 x = ray.origin + hit.t * ray.dir;
  // Two-sided surfaces: the normal faces the eye.
  const Vec3 n = haze::dot(hit.normal, ray.dir) > 0 ? -1.0 * hit.normal : hit.normal;
  Rgb reflected{0, 0, 0};
  for (std::size_t li = 0; li < m_scene.lights.size(); ++li) {
    const PointLight& light = m_scene.lights[li];
    const Vec3 to_light = light.position - x;
    const double d = haze::length(to_light);
    if (!(d > 0)) continue;
    const Vec3 wi = (1.0 / d) * to_light;
    const double cos_i = haze::dot(n, wi);
    if (cos_i <= 0) continue;
    if (blocked ? blocked[li] : m_rays.segment_occluded(light.position, x)) continue;
    // ς = axis·(x - light)/d, the direction in which the light emits towards x.
    const double D = light.distribution(-haze::dot(light.axis, wi));
    for (int c = 0; c < 3; ++c)
      reflected[c] += object.albedo[c] / std::numbers::pi * cos_i * light.intensity[c] * D *
                      std::exp(-sigma_t[c] * d) / (d * d);
  }
  for (int c = 0; c < 3; ++c) out[c] = std::exp(-sigma_t[c] * hit.t) * reflected[c];
  return out;
}

void Integrator::shadow_stats(const Ray& ray, Vec3 light, double t_s,
                              const std::vector<shadows::Interval>& intervals, double& fraction,
                              int& boundaries) {
  boundaries = shadows::boundary_count(intervals, t_s);
  fraction = t_s > 0 ? std::clamp(shadows::SegmentMeasure(ray.origin, ray.dir, light, t_s).of(intervals), 0.0, 1.0)
                     : 0.0;
}

void Integrator::add_medium(const Ray& ray, std::size_t li,
                            const std::vector<shadows::Interval>& intervals, TraceState& state,
                            RaySample& s) const {
  s.lit_intervals += static_cast<int>(intervals.size());
  if (intervals.empty()) return;
  const Medium& medium = m_scene.medium;
  const PointLight& light = m_scene.lights[li];
  const ChannelGroups groups(medium, light);
  if (groups.count == 0) return;
  // One prepare per (ray, light), shared by intervals and channels.
  const al::RayLightGeometry g =
      al::ray_light_geometry(ray.origin, ray.dir, light.position, light.axis);
  state.scratch->method->prepare(g, medium.phase, light.distribution);
  // One batch for every (distinct σt of a lit channel, lit interval) pair: SIMD lanes of
  // the closed form (batch.hpp), equal to per-interval evaluate() up to rounding.
  state.scratch->lane_sigma.clear();
  state.scratch->lane_t0.clear();
  state.scratch->lane_t1.clear();
  for (int k = 0; k < groups.count; ++k)
    for (const auto& iv : intervals) {
      state.scratch->lane_sigma.push_back(groups.distinct[k]);
      state.scratch->lane_t0.push_back(iv.t0);
      state.scratch->lane_t1.push_back(iv.t1);
    }
  state.scratch->lane_out.resize(state.scratch->lane_sigma.size());
  state.scratch->method->evaluate_batch(state.scratch->lane_sigma, state.scratch->lane_t0, state.scratch->lane_t1, state.scratch->lane_out);
  groups.accumulate(state.scratch->lane_out.data(), intervals.size(), medium, light, s.medium);
}

void Integrator::add_medium_packet(const Ray* rays, int n, std::size_t li,
                                   std::vector<shadows::Interval>* const* intervals,
                                   TraceState& state, RaySample* out) const {
  const Medium& medium = m_scene.medium;
  const PointLight& light = m_scene.lights[li];
  for (int i = 0; i < n; ++i) out[i].lit_intervals += static_cast<int>(intervals[i]->size());
  // The distinct σt of the lit channels, as in add_medium.
  const ChannelGroups groups(medium, light);
  if (groups.count == 0) return;
  const al::CosinePolynomial& phase = medium.phase.pieces()[0].poly;
  const al::CosinePolynomial& distribution = light.distribution.pieces()[0].poly;
  al::ClosedFormRayBatch& batch = state.scratch->ray_batch;
  batch.clear();
  state.scratch->ray_lane_start.assign(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i) {
    const std::vector<shadows::Interval>& iv = *intervals[i];
    state.scratch->ray_lane_start[i] = batch.lanes();
    if (iv.empty()) continue;
    const int r = batch.add_ray(
        al::ray_light_geometry(rays[i].origin, rays[i].dir, light.position, light.axis), phase,
        distribution);
    for (int k = 0; k < groups.count; ++k)
      for (const auto& v : iv) batch.add_lane(r, groups.distinct[k], v.t0, v.t1);
  }
  const std::span<const double> a_out = batch.evaluate();
  for (int i = 0; i < n; ++i)
    if (!intervals[i]->empty())
      groups.accumulate(a_out.data() + state.scratch->ray_lane_start[i], intervals[i]->size(), medium, light,
                        out[i].medium);
}

RaySample Integrator::trace(const Ray& ray, TraceState& state) const {
  RaySample s;
  const shadows::Hit hit = m_rays.intersect(ray);
  const double t_s = hit.t;
  s.z = t_s;
  for (std::size_t li = 0; li < m_scene.lights.size(); ++li) {
    const Vec3 light = m_scene.lights[li].position;
    m_shadows->lit_intervals(ray, light, t_s, state.scratch->intervals);
    if (li < state.scratch->lit_fraction.size())
      shadow_stats(ray, light, t_s, state.scratch->intervals, state.scratch->lit_fraction[li], state.scratch->shadow_boundaries[li]);
    add_medium(ray, li, state.scratch->intervals, state, s);
  }
  s.surface = surface_term(ray, hit);
  return s;
}

void Integrator::trace_packet(const Ray* rays, int n, TraceState& state, RaySample* out) const {
  constexpr int P = shadows::RayScene::packet_size;
  n = std::min(n, P);
  shadows::Hit hits[P];
  m_rays.intersect_packet(rays, n, hits);
  double t_s[P];
  for (int i = 0; i < n; ++i) {
    out[i] = RaySample{};
    t_s[i] = hits[i].t;
    out[i].z = t_s[i];
  }
  const std::size_t lights = m_scene.lights.size();
  state.scratch->packet_lit_fraction.resize(P * lights);
  state.scratch->packet_boundaries.resize(P * lights);
  std::vector<shadows::Interval>* outs[P];
  for (int i = 0; i < n; ++i) outs[i] = &state.scratch->packet_intervals[i];
  // Per ray i and light l: the surface point's shadow ray is blocked (surface_term's test,
  // traced as a packet), at [i · lights + l].
  state.scratch->packet_blocked.resize(P * lights);
  for (std::size_t li = 0; li < lights; ++li) {
    const PointLight& light = m_scene.lights[li];
    m_shadows->lit_intervals_packet(rays, t_s, n, light.position, outs);
    for (int i = 0; i < n; ++i)
      shadow_stats(rays[i], light.position, t_s[i], *outs[i], state.scratch->packet_lit_fraction[i * lights + li],
                   state.scratch->packet_boundaries[i * lights + li]);
    // The closed form on plain polynomials: one SIMD batch over all the packet's rays.
    if (m_closed_form && m_scene.medium.phase.is_polynomial() && light.distribution.is_polynomial())
      add_medium_packet(rays, n, li, outs, state, out);
    else
      for (int i = 0; i < n; ++i) add_medium(rays[i], li, *outs[i], state, out[i]);
    // The surface points' shadow rays towards this light (RayScene::segment_occluded's test).
    Vec3 dirs[P];
    double t_far[P];
    bool hit_blocked[P];
    for (int i = 0; i < n; ++i) {
      dirs[i] = rays[i].dir;
      t_far[i] = 0;  // never blocked: no surface
      if (hits[i].hit())
        shadows::RayScene::shadow_ray(light.position, rays[i].origin + hits[i].t * rays[i].dir,
                                      dirs[i], t_far[i]);
    }
    m_rays.occluded_packet(light.position, dirs, t_far, n, hit_blocked);
    for (int i = 0; i < n; ++i) state.scratch->packet_blocked[i * lights + li] = hit_blocked[i];
  }
  for (int i = 0; i < n; ++i)
    out[i].surface = surface_term(rays[i], hits[i], state.scratch->packet_blocked.data() + i * lights);
}

RaySample Integrator::trace_mc(const Ray& ray, std::mt19937_64& rng) const {
  RaySample s;
  const shadows::Hit hit = m_rays.intersect(ray);
  const double t_s = hit.t;
  s.z = t_s;
  const Medium& medium = m_scene.medium;
  const Rgb sigma_t = medium.sigma_t();
  // Distance sampling uses the channels' mean extinction: one pdf for all channels keeps the
  // estimator unbiased for each of them.
  const double sigma_bar = (sigma_t[0] + sigma_t[1] + sigma_t[2]) / 3;
  for (const PointLight& light : m_scene.lights) {
    const Vec3 w = light.position - ray.origin;
    const double x_h = haze::dot(w, ray.dir);
    const double h = std::max(haze::length(w - x_h * ray.dir), 1e-9 * std::max(1.0, haze::length(w)));
    const double th_a = std::atan2(-x_h, h);
    const double th_b = std::isinf(t_s) ? std::numbers::pi / 2 : std::atan2(t_s - x_h, h);
    // Equiangular pdf in t: h / ((θb - θa)(h² + (t - x_h)²)).
    const auto pdf_equiangular = [&](double t) {
      return h / ((th_b - th_a) * (h * h + (t - x_h) * (t - x_h)));
    };
    // Distance pdf on [0, t_s]: truncated exponential, uniform when σ̄ = 0 (only if t_s < ∞).
    const bool has_distance = sigma_bar > 0 || !std::isinf(t_s);
    const double norm = sigma_bar > 0 ? -std::expm1(-sigma_bar * t_s) : 0;
    const auto pdf_distance = [&](double t) {
      if (!has_distance) return 0.0;
      if (sigma_bar > 0) return sigma_bar * std::exp(-sigma_bar * t) / norm;
      return 1 / t_s;
    };
    const auto contribute = [&](double t) {
      if (!(t >= 0 && t <= t_s) || std::isinf(t)) return;
      const Vec3 x = ray.origin + t * ray.dir;
      const Vec3 q = x - light.position;
      const double d = haze::length(q);
      if (!(d > 0)) return;
      if (m_rays.segment_occluded(light.position, x)) return;
      const Vec3 w_in = (1.0 / d) * q;
      const double mu = -haze::dot(w_in, ray.dir);
      const double pd = pdf_equiangular(t) + pdf_distance(t);
      const double angular = medium.phase(mu) * light.distribution(haze::dot(light.axis, w_in));
      for (int c = 0; c < 3; ++c)
        s.medium[c] += medium.sigma_s[c] * light.intensity[c] * angular *
                       std::exp(-sigma_t[c] * (t + d)) / (d * d) / pd;
    };
    if (th_b > th_a) contribute(x_h + h * std::tan(th_a + uniform(rng) * (th_b - th_a)));
    if (has_distance) {
      const double u = uniform(rng);
      contribute(sigma_bar > 0 ? -std::log1p(-u * norm) / sigma_bar : u * t_s);
    }
  }
  s.surface = surface_term(ray, hit);
  return s;
}

Frame render(const Scene& scene, const RenderOptions& options) {
  const Integrator integrator(scene, options.method, options.shadows);
  return render(integrator, options);
}

Frame render(const Integrator& integrator, const RenderOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const Camera& cam = integrator.scene().camera;
  if (options.spp < 1) throw std::invalid_argument("spp must be at least 1");
  Frame f;
  f.full_width = cam.width;
  f.full_height = cam.height;
  f.window = options.has_crop ? options.crop : Crop{0, cam.width, 0, cam.height};
  const Crop& w = f.window;
  if (w.x0 < 0 || w.y0 < 0 || w.x1 > cam.width || w.y1 > cam.height || w.x0 >= w.x1 || w.y0 >= w.y1)
    throw std::invalid_argument("crop window " + std::to_string(w.x0) + "," + std::to_string(w.x1) +
                                "," + std::to_string(w.y0) + "," + std::to_string(w.y1) +
                                " is not inside the " + std::to_string(cam.width) + "x" +
                                std::to_string(cam.height) + " frame (expected 0 <= x0 < x1 <= " +
                                std::to_string(cam.width) + ", 0 <= y0 < y1 <= " +
                                std::to_string(cam.height) + ")");
  const bool mc = integrator.monte_carlo();
  f.channels = {"R", "G", "B", "medium.R", "medium.G", "medium.B",
                "surface.R", "surface.G", "surface.B", "Z", "lit_intervals"};
  if (mc) {
    f.channels.push_back("stderr.R");
    f.channels.push_back("stderr.G");
    f.channels.push_back("stderr.B");
  }
  // Per-light shadow AOVs (analytic methods): lit_fraction.L<i>, shadow_boundaries.L<i>.
  const std::size_t lights = mc ? 0 : integrator.scene().lights.size();
  const std::size_t light_channels = f.channels.size();
  for (std::size_t i = 0; i < lights; ++i) {
    f.channels.push_back("lit_fraction.L" + std::to_string(i));
    f.channels.push_back("shadow_boundaries.L" + std::to_string(i));
  }
  const std::size_t nc = f.channels.size();
  f.pixels.assign(static_cast<std::size_t>(w.width()) * w.height() * nc, 0.0f);

  constexpr int tile = Frame::tile_size;
  const int tiles_x = (w.width() + tile - 1) / tile, tiles_y = (w.height() + tile - 1) / tile;
  const int tiles = tiles_x * tiles_y;
  f.tile_done.assign(tiles, 0);
  // Resume: keep the finished tiles of a partial frame of the same window and channels.
  if (options.resume) adopt_finished_tiles(*options.resume, f);
  const auto cancelled = [&] { return options.cancel && options.cancel->load(std::memory_order_relaxed); };
  const int spp = options.spp;
  const SubpixelPattern pattern(spp);
  std::mutex progress_mutex;
  int done = static_cast<int>(std::count(f.tile_done.begin(), f.tile_done.end(), 1));

  tbb::enumerable_thread_specific<TraceState> states([&] { return integrator.make_state(); });
  // The sums over a pixel's camera rays, and the pixel written from them.
  struct PixelSum {
    Rgb sum{}, sum2{}, med{}, surf{};
    double z_sum = 0, lit = 0;
    int z_hits = 0;
    void add(const RaySample& s) {
      const Rgb l = s.radiance();
      for (int c = 0; c < 3; ++c) {
        sum[c] += l[c];
        sum2[c] += l[c] * l[c];
        med[c] += s.medium[c];
        surf[c] += s.surface[c];
      }
      if (!std::isinf(s.z)) z_sum += s.z, ++z_hits;
      lit += s.lit_intervals;
    }
  };
  // light_sums: the pixel's 2 · lights sums of lit fraction and boundary count.
  const auto write_pixel = [&](int px, int py, const PixelSum& a, const double* light_sums) {
    float* out = &f.pixels[(static_cast<std::size_t>(py - w.y0) * w.width() + (px - w.x0)) * nc];
    for (int c = 0; c < 3; ++c) {
      out[c] = to_pixel(a.sum[c] / spp);
      out[3 + c] = to_pixel(a.med[c] / spp);
      out[6 + c] = to_pixel(a.surf[c] / spp);
    }
    out[9] = a.z_hits ? static_cast<float>(a.z_sum / a.z_hits) : std::numeric_limits<float>::infinity();
    out[10] = static_cast<float>(a.lit / spp);
    for (std::size_t i = 0; i < 2 * lights; ++i)
      out[light_channels + i] = static_cast<float>(light_sums[i] / spp);
    if (mc) {
      for (int c = 0; c < 3; ++c) {
        const double mean = a.sum[c] / spp;
        const double var = spp > 1 ? std::max(0.0, (a.sum2[c] - spp * mean * mean) / (spp - 1)) : 0.0;
        out[11 + c] = to_pixel(std::sqrt(var / spp));
      }
    }
  };
  const auto finish_tile = [&](int tile_index) {
    f.tile_done[tile_index] = 1;
    if (options.progress) {
      std::lock_guard lock(progress_mutex);
      options.progress(++done, tiles);
    }
  };
  // The analytic methods trace 4×4 pixel blocks (one sub-pixel sample of each) as Embree
  // packets. The blocks are aligned to the full frame, not to the window or the tile, and a
  // block always holds all of its pixels inside the frame (those outside the tile are traced
  // and dropped), so every pixel sees the same packets in a crop, a resumed render or any
  // thread count as in the full frame.
  constexpr int block = 4;
  static_assert(block * block <= shadows::RayScene::packet_size);
  const auto render_tile_packets = [&](int tile_index) {
    TraceState& state = states.local();
    const int tx = tile_index % tiles_x, ty = tile_index / tiles_x;
    const int x_lo = w.x0 + tx * tile, x_hi = std::min(w.x1, x_lo + tile);
    const int y_lo = w.y0 + ty * tile, y_hi = std::min(w.y1, y_lo + tile);
    std::vector<double>& light_sums = state.scratch->pixel_sums;  // [pixel of the block][2 · lights]
    for (int by = y_lo / block * block; by < y_hi; by += block) {
      if (cancelled()) return;  // the tile stays unfinished
      for (int bx = x_lo / block * block; bx < x_hi; bx += block) {
        int px_of[block * block], py_of[block * block];
        int n = 0;
        for (int j = 0; j < block; ++j)
          for (int i = 0; i < block; ++i)
            if (bx + i < cam.width && by + j < cam.height) {
              px_of[n] = bx + i;
              py_of[n] = by + j;
              ++n;
            }
        PixelSum acc[block * block];
        light_sums.assign(static_cast<std::size_t>(n) * 2 * lights, 0.0);
        shadows::Ray rays[block * block];
        RaySample samples[block * block];
        for (int k = 0; k < spp; ++k) {
          const auto [sx, sy] = pattern.point(k);
          for (int r = 0; r < n; ++r) rays[r] = integrator.camera_ray(px_of[r] + sx, py_of[r] + sy);
          integrator.trace_packet(rays, n, state, samples);
          for (int r = 0; r < n; ++r) {
            acc[r].add(samples[r]);
            for (std::size_t i = 0; i < lights; ++i) {
              light_sums[(r * lights + i) * 2] += state.scratch->packet_lit_fraction[r * lights + i];
              light_sums[(r * lights + i) * 2 + 1] += state.scratch->packet_boundaries[r * lights + i];
            }
          }
        }
        for (int r = 0; r < n; ++r)
          if (px_of[r] >= x_lo && px_of[r] < x_hi && py_of[r] >= y_lo && py_of[r] < y_hi)
            write_pixel(px_of[r], py_of[r], acc[r], light_sums.data() + r * 2 * lights);
      }
    }
    finish_tile(tile_index);
  };
  // Monte Carlo: pixel by pixel, each with its own generator.
  const auto render_tile = [&](int tile_index) {
    if (f.tile_done[tile_index]) return;
    if (!mc) return render_tile_packets(tile_index);
    const int tx = tile_index % tiles_x, ty = tile_index / tiles_x;
    for (int py = w.y0 + ty * tile; py < std::min(w.y1, w.y0 + (ty + 1) * tile); ++py) {
      if (cancelled()) return;  // the tile stays unfinished
      for (int px = w.x0 + tx * tile; px < std::min(w.x1, w.x0 + (tx + 1) * tile); ++px) {
        // Per-pixel generator: depends only on the seed and the full-frame coordinates.
        std::mt19937_64 rng(splitmix64(options.seed ^ splitmix64((static_cast<std::uint64_t>(py) << 32) |
                                                                 static_cast<std::uint32_t>(px))));
        PixelSum acc;
        for (int k = 0; k < spp; ++k) {
          const double jx = uniform(rng), jy = uniform(rng);
          const auto [sx, sy] = pattern.jittered(k, jx, jy);
          acc.add(integrator.trace_mc(integrator.camera_ray(px + sx, py + sy), rng));
        }
        write_pixel(px, py, acc, nullptr);  // no per-light channels for mc
      }
    }
    finish_tile(tile_index);
  };
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int>& r) {
      for (int i = r.begin(); i < r.end(); ++i) render_tile(i);
    });
  });
  f.camera_rays = static_cast<std::uint64_t>(w.width()) * w.height() * spp;
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return f;
}

}  // namespace haze::renderer
