#include "haze/renderer/subpixel.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace haze::renderer {

namespace {

using V = std::array<std::int64_t, 2>;
std::int64_t dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1]; }

// Lagrange–Gauss reduction of the basis (1, g), (0, n) of the lattice {(k, k·g mod n)} + nZ²:
// on return a is a shortest non-zero vector and b the shortest independent of it.
void lattice_reduce(std::int64_t n, std::int64_t g, V& a, V& b) {
  a = {1, g};
  b = {0, n};
  if (dot(a, a) > dot(b, b)) std::swap(a, b);
  for (;;) {
    // b − μa with μ the nearest integer to (a·b)/(a·a).
    const std::int64_t aa = dot(a, a), ab = dot(a, b);
    const std::int64_t mu = (2 * ab + (ab >= 0 ? aa : -aa)) / (2 * aa);
    b = {b[0] - mu * a[0], b[1] - mu * a[1]};
    if (dot(b, b) >= dot(a, a)) return;
    std::swap(a, b);
  }
}

// x mod 1 in [0, 1).
double wrap(double x) {
  const double r = x - std::floor(x);
  return r < 1 ? r : std::nextafter(1.0, 0.0);
}

}  // namespace

SubpixelPattern::SubpixelPattern(int n) : m_n(n) {
  if (n < 1) throw std::invalid_argument("spp must be at least 1");
  const int m = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  if (m * m == n) {
    m_grid = m;
    return;
  }
  m_grid = 0;
  // The largest shortest vector; among equals, a g coprime to n (one point per row too),
  // then the smallest g.
  std::int64_t best = -1;
  bool best_coprime = false;
  for (int g = 1; g <= n / 2; ++g) {
    const bool coprime = std::gcd(g, n) == 1;
    V a, b;
    lattice_reduce(n, g, a, b);
    if (dot(a, a) > best || (dot(a, a) == best && coprime && !best_coprime)) {
      best = dot(a, a);
      best_coprime = coprime;
      m_g = g;
      m_b1[0] = a[0], m_b1[1] = a[1], m_b2[0] = b[0], m_b2[1] = b[1];
    }
  }
}

std::array<double, 2> SubpixelPattern::point(int k) const {
  if (m_grid > 0) {
    const int ix = k % m_grid, iy = k / m_grid;
    return {(ix + 0.5) / m_grid, (iy + 0.5) / m_grid};
  }
  const std::int64_t y = static_cast<std::int64_t>(k) * m_g % m_n;
  return {(k + 0.5) / m_n, (static_cast<double>(y) + 0.5) / m_n};
}

std::array<double, 2> SubpixelPattern::jittered(int k, double u, double v) const {
  if (m_grid > 0) {
    const int ix = k % m_grid, iy = k / m_grid;
    return {(ix + u) / m_grid, (iy + v) / m_grid};
  }
  const std::int64_t y = static_cast<std::int64_t>(k) * m_g % m_n;
  const double x0 = k + u * static_cast<double>(m_b1[0]) + v * static_cast<double>(m_b2[0]);
  const double y0 = static_cast<double>(y) + u * static_cast<double>(m_b1[1]) + v * static_cast<double>(m_b2[1]);
  return {wrap(x0 / m_n), wrap(y0 / m_n)};
}

double SubpixelPattern::min_distance() const {
  if (m_grid > 0) return 1.0 / m_grid;
  const double b1 = std::hypot(static_cast<double>(m_b1[0]), static_cast<double>(m_b1[1]));
  return b1 / m_n;
}

}  // namespace haze::renderer
