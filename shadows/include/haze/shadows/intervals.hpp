#pragma once
// Lit intervals of a view ray: sorted, disjoint [t0, t1] pieces of [0, t_surface].
#include <vector>

#include "haze/base/vec3.hpp"

namespace haze::shadows {

struct Interval {
  double t0 = 0;  // start, ray parameter (scene units)
  double t1 = 0;  // end, ≥ t0; may be +∞
};

// Total length of the intervals (+∞ if any is unbounded).
double total_length(const std::vector<Interval>& intervals);

// Number of interval ends strictly inside (0, t_max): the shadow boundaries a ray crosses.
int boundary_count(const std::vector<Interval>& intervals, double t_max);

// The map of a view ray's segment [0, t_max] onto [0, 1] in which lit shares are measured:
// t/t_max for a finite segment; for t_max = +∞ (an escaping ray, whose length is unbounded)
// the share of the angle θ = atan((t − x_h)/h) the ray subtends at the light. The lit_fraction
// AOV and haze study shadows both measure with it. t_max must be > 0.
class SegmentMeasure {
 public:
  SegmentMeasure(haze::Vec3 origin, haze::Vec3 dir, haze::Vec3 light, double t_max);
  double operator()(double t) const;
  // Σ m(t1) − m(t0) over the intervals.
  double of(const std::vector<Interval>& intervals) const;

 private:
  double m_t_max, m_x_h = 0, m_h = 1, m_theta0 = 0;
};

}  // namespace haze::shadows
