#pragma once
// The contents of TraceState (render.hpp): private to the renderer.
#include <array>
#include <memory>
#include <vector>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/renderer/render.hpp"
#include "haze/shadows/intervals.hpp"
#include "haze/shadows/ray_scene.hpp"

namespace haze::renderer {

// Per-thread scratch: the segment method (stateful between prepare and evaluate) and the
// interval buffer, reused so that the hot path allocates nothing.
struct TraceScratch {
  // The segment method behind the piecewise splitter (plain polynomials pass straight through).
  std::unique_ptr<airlight::PiecewiseMethod> method;
  std::vector<shadows::Interval> intervals;
  // Per light, written by trace() for the last ray: the lit fraction of [0, t_s] (of its
  // length; of the angle it subtends at the light when the ray escapes) and the number of
  // shadow boundaries inside (0, t_s).
  std::vector<double> lit_fraction;
  std::vector<int> shadow_boundaries;
  std::vector<double> pixel_sums;  // render()'s per-block sums of packet_lit_fraction / packet_boundaries
  // Lanes of the batched segment evaluation: (σt, t0, t1) in, A out.
  std::vector<double> lane_sigma, lane_t0, lane_t1, lane_out;
  // trace_packet(): the intervals of each ray of the packet, and per ray i and light l the
  // lit fraction and boundary count at [i · lights + l].
  std::array<std::vector<shadows::Interval>, shadows::RayScene::packet_size> packet_intervals;
  std::vector<double> packet_lit_fraction;
  std::vector<int> packet_boundaries;
  std::vector<char> packet_blocked;  // surface shadow rays, [i · lights + l]
  // trace_packet() with the closed form and plain polynomials: the lanes of all the packet's
  // rays for one light in one SIMD batch.
  airlight::ClosedFormRayBatch ray_batch;
  std::vector<std::size_t> ray_lane_start;
};

}  // namespace haze::renderer
