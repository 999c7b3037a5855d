#include "haze/shadows/intervals.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace haze::shadows {

double total_length(const std::vector<Interval>& intervals) {
  double sum = 0;
  for (const auto& i : intervals) sum += i.t1 - i.t0;
  return sum;
}

int boundary_count(const std::vector<Interval>& intervals, double t_max) {
  int n = 0;
  for (const auto& i : intervals) n += (i.t0 > 0) + (i.t1 < t_max);
  return n;
}

SegmentMeasure::SegmentMeasure(haze::Vec3 origin, haze::Vec3 dir, haze::Vec3 light,
                               double t_max)
    : m_t_max(t_max) {
  if (!std::isinf(t_max)) return;
  const haze::Vec3 w = light - origin;
  m_x_h = haze::dot(w, dir);
  m_h = std::max(haze::length(w - m_x_h * dir), 1e-12 * std::max(1.0, haze::length(w)));
  m_theta0 = std::atan2(-m_x_h, m_h);
}

double SegmentMeasure::operator()(double t) const {
  if (!std::isinf(m_t_max)) return t / m_t_max;
  if (std::isinf(t)) return 1;
  return (std::atan2(t - m_x_h, m_h) - m_theta0) / (std::numbers::pi / 2 - m_theta0);
}

double SegmentMeasure::of(const std::vector<Interval>& intervals) const {
  double s = 0;
  for (const auto& i : intervals) s += (*this)(i.t1) - (*this)(i.t0);
  return s;
}

}  // namespace haze::shadows
