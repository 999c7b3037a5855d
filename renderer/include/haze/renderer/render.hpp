#pragma once
// The integrator and the frame it produces.
//
// Per pixel, per camera ray (conventions §1, seed paper eq. 1-8):
//   - the primary ray finds the visible surface at t_s (or escapes, t_s = +∞);
//   - per light, the shadow method splits [0, t_s] into lit intervals; the segment method is
//     prepared once per (ray, light) and evaluated on every interval, once per distinct σt
//     among R, G, B; the medium radiance is Σ σs·I·A;
//   - the surface term is paper eq. 8: Lambertian albedo/π · cos · I · D(ς) · e^{-σt d}/d²,
//     tested with a shadow ray, and attenuated by e^{-σt t_s} towards the eye;
//   - a ray that escapes sees the background attenuated by e^{-σt·∞} (0 unless σt = 0).
// Method "mc" instead estimates the medium integral by Monte Carlo (see trace_mc).
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/method.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/renderer/scene.hpp"
#include "haze/shadows/shadow_method.hpp"

namespace haze::renderer {

// A pixel window [x0, x1) × [y0, y1) of the full frame (pixels, y down from the top).
struct Crop {
  int x0 = 0, x1 = 0, y0 = 0, y1 = 0;
  int width() const { return x1 - x0; }
  int height() const { return y1 - y0; }
};

struct Frame;

struct RenderOptions {
  std::string method = "closed-form";  // segment method name, or "mc"
  std::string shadows{shadows::default_shadow_method};
  int spp = 1;               // camera rays per pixel (≥ 1)
  std::uint64_t seed = 0;    // Monte Carlo seed (mc only; jitter is per pixel from it)
  int threads = 0;           // 0: all hardware threads
  bool has_crop = false;
  Crop crop;                 // used when has_crop
  // Called (from worker threads, serialised) after each finished tile with the number of
  // tiles done and in total.
  std::function<void(int done, int total)> progress;
  // Cancellation (SIGINT/SIGTERM): when *cancel becomes true, workers abandon the tile they are
  // in at the next pixel row and start no other; render() returns with Frame::complete() false.
  const std::atomic<bool>* cancel = nullptr;
  // Resume (partial.hpp): a frame of the same window and channels whose tiles marked in its
  // tile_done are kept as they are; only the others are rendered.
  const Frame* resume = nullptr;
};

// The rendered window with its channels, pixel-interleaved, row-major from the top.
struct Frame {
  int full_width = 0, full_height = 0;  // the whole image
  Crop window;                          // the part rendered
  std::vector<std::string> channels;    // names, e.g. R, G, B, medium.R, ..., Z, lit_intervals
  std::vector<float> pixels;            // window.width·window.height·channels.size()
  double seconds = 0;                   // wall time of the render
  std::uint64_t camera_rays = 0;
  // The window is rendered in tile_size × tile_size tiles, row-major from the window's
  // top-left corner (the last row and column of tiles may be smaller); tile_done[i] is 1 once
  // tile i is finished (all 1 unless the render was cancelled).
  static constexpr int tile_size = 16;
  std::vector<std::uint8_t> tile_done;
  bool complete() const;
  float at(int x, int y, int c) const {
    return pixels[(static_cast<std::size_t>(y) * window.width() + x) * channels.size() + c];
  }
};

// What one camera ray sees, split into the parts written as AOVs.
struct RaySample {
  Rgb medium{0, 0, 0};   // single-scattered radiance of the medium along the ray
  Rgb surface{0, 0, 0};  // surface or background radiance, attenuated to the eye
  double z = std::numeric_limits<double>::infinity();  // distance to the visible surface
  int lit_intervals = 0;  // summed over lights
  Rgb radiance() const {
    return {medium[0] + surface[0], medium[1] + surface[1], medium[2] + surface[2]};
  }
};

// Per-thread scratch of trace() and trace_packet(): the segment method (stateful between
// prepare and evaluate) and the buffers reused so that the hot path allocates nothing. Its
// contents are the integrator's (renderer/src/trace_state.hpp); callers make one with
// Integrator::make_state() per thread and read the per-light statistics of the last call.
struct TraceScratch;
class TraceState {
 public:
  TraceState();
  ~TraceState();
  TraceState(TraceState&&) noexcept;
  TraceState& operator=(TraceState&&) noexcept;
  // Per light, written by trace() for the last ray: the lit fraction of [0, t_s] (of its
  // length; of the angle it subtends at the light when the ray escapes) and the number of
  // shadow boundaries inside (0, t_s).
  const std::vector<double>& lit_fraction() const;
  const std::vector<int>& shadow_boundaries() const;
  // The same for trace_packet(), per ray i and light l at [i · lights + l].
  const std::vector<double>& packet_lit_fraction() const;
  const std::vector<int>& packet_boundaries() const;

  std::unique_ptr<TraceScratch> scratch;  // the integrator's, opaque outside it
};

class Integrator {
 public:
  // Builds the ray-tracing scene once. `method` is a segment method name (methods.hpp) or
  // "mc"; throws std::invalid_argument for unknown method or shadow names.
  Integrator(const Scene& scene, const std::string& method, const std::string& shadows);
  // Same with a caller-supplied segment method factory (tests).
  Integrator(const Scene& scene,
             std::function<std::unique_ptr<airlight::SegmentMethod>()> method_factory,
             const std::string& shadows);

  bool monte_carlo() const { return m_mc; }
  // The camera ray through the point (x, y) of the image plane, in pixels from the top-left
  // corner of the full frame (pixel centres at +0.5).
  shadows::Ray camera_ray(double x, double y) const;
  // A fresh per-thread state.
  TraceState make_state() const;
  // The analytic estimate for one ray.
  RaySample trace(const shadows::Ray& ray, TraceState& state) const;
  // trace() for up to shadows::RayScene::packet_size rays at once (out[i] for rays[i]), with
  // the primary rays, the shadow-volume queries and the surface's shadow rays traced as Embree
  // packets (coherent rays, such as a 4×4 pixel block's, share the traversal); the per-light
  // statistics go to state.packet_lit_fraction() / packet_boundaries(). Equal to trace() ray by
  // ray except where Embree's packet and single-ray kernels differ within single precision
  // (rays grazing an edge); for a given set of rays the result is always the same.
  void trace_packet(const shadows::Ray* rays, int n, TraceState& state, RaySample* out) const;
  // One unbiased Monte Carlo sample for one ray: per light, one equiangular and one
  // exponential-distance sample of the medium integral combined by the balance heuristic
  // (one-sample MIS), each with a shadow ray; the surface term as in trace().
  RaySample trace_mc(const shadows::Ray& ray, std::mt19937_64& rng) const;

  const Scene& scene() const { return m_scene; }
  const shadows::RayScene& ray_scene() const { return m_rays; }
  std::string shadow_name() const { return m_shadows->name(); }

 private:
  Integrator(const Scene& scene, const std::vector<shadows::TriangleMesh>& meshes,
             std::function<std::unique_ptr<airlight::SegmentMethod>()> method_factory,
             const std::string& shadows);
  // blocked[l] != 0: light l's shadow ray from the surface point is blocked; nullptr to trace
  // those rays here.
  Rgb surface_term(const shadows::Ray& ray, const shadows::Hit& hit,
                   const char* blocked = nullptr) const;
  // The lit fraction and the boundary count of [0, t_s] for the intervals of one light.
  static void shadow_stats(const shadows::Ray& ray, Vec3 light, double t_s,
                           const std::vector<shadows::Interval>& intervals, double& fraction,
                           int& boundaries);
  // Adds light li's single scattering over `intervals` to s.medium (and their count).
  void add_medium(const shadows::Ray& ray, std::size_t li,
                  const std::vector<shadows::Interval>& intervals, TraceState& state,
                  RaySample& s) const;
  // add_medium for the n rays of a packet at once (the closed form batched across the rays);
  // only for plain polynomial phase and distribution with the closed-form method.
  void add_medium_packet(const shadows::Ray* rays, int n, std::size_t li,
                         std::vector<shadows::Interval>* const* intervals, TraceState& state,
                         RaySample* out) const;

  const Scene& m_scene;
  shadows::RayScene m_rays;
  std::unique_ptr<shadows::ShadowMethod> m_shadows;
  std::function<std::unique_ptr<airlight::SegmentMethod>()> m_factory;
  bool m_mc = false;
  bool m_closed_form = false;  // the segment method is "closed-form" (cross-ray batching)
  // Camera frame.
  Vec3 m_eye, m_forward, m_right, m_up;
  double m_tan_half = 0;
};

// Renders the scene (or the crop window) with TBB over 16×16 tiles. Every pixel depends
// only on its own coordinates, the options and the seed, so a crop reproduces exactly the
// full frame's pixels and the result does not depend on the thread count.
// Throws std::invalid_argument for bad options (method, shadows, spp, crop).
Frame render(const Scene& scene, const RenderOptions& options);
// Same with an existing integrator.
Frame render(const Integrator& integrator, const RenderOptions& options);

}  // namespace haze::renderer
