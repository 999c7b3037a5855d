#include "haze/fit/plot.hpp"

#include "haze/images/plugin.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace haze::fit {

namespace {

using Rgb = std::array<float, 3>;

// An RGB float canvas with anti-aliased disks (coverage by distance to the centre).
class Canvas {
 public:
  explicit Canvas(int size) : m_size(size), m_pixels(static_cast<std::size_t>(size) * size * 3, 1.0f) {}

  void disk(double x, double y, double radius, const Rgb& c) {
    const int x0 = std::max(0, static_cast<int>(std::floor(x - radius - 1)));
    const int x1 = std::min(m_size - 1, static_cast<int>(std::ceil(x + radius + 1)));
    const int y0 = std::max(0, static_cast<int>(std::floor(y - radius - 1)));
    const int y1 = std::min(m_size - 1, static_cast<int>(std::ceil(y + radius + 1)));
    for (int py = y0; py <= y1; ++py)
      for (int px = x0; px <= x1; ++px) {
        const double d = std::hypot(px + 0.5 - x, py + 0.5 - y);
        const float a = static_cast<float>(std::clamp(radius + 0.5 - d, 0.0, 1.0));
        if (a <= 0) continue;
        float* p = &m_pixels[(static_cast<std::size_t>(py) * m_size + px) * 3];
        for (int k = 0; k < 3; ++k) p[k] = p[k] * (1 - a) + c[k] * a;
      }
  }

  void line(double xa, double ya, double xb, double yb, double width, const Rgb& c) {
    const double len = std::hypot(xb - xa, yb - ya);
    const int steps = std::max(1, static_cast<int>(std::ceil(len / 0.5)));
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      disk(xa + t * (xb - xa), ya + t * (yb - ya), width / 2, c);
    }
  }

  void write(const std::string& path) const {
    std::vector<unsigned char> bytes(m_pixels.size());
    for (std::size_t i = 0; i < bytes.size(); ++i)
      bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(m_pixels[i], 0.0f, 1.0f) * 255.0f));
    haze::images::WriteRequest r;
    r.width = r.height = m_size;
    r.bytes = bytes.data();
    const std::string error = haze::images::images().write(path, r);
    if (!error.empty()) throw std::runtime_error("cannot write plot " + path + ": " + error);
  }

 private:
  int m_size;
  std::vector<float> m_pixels;
};

}  // namespace

void write_polar_plot(const std::string& path, const SymmetricProfile& profile, const FitResult& fit, int size) {
  size = std::max(size, 64);
  Canvas canvas(size);
  const double cx = size / 2.0, cy = size / 2.0, radius = 0.45 * size;
  const double deg = std::numbers::pi / 180;
  // Point at angle θ from the downward axis, on the right (side = +1) or left (−1) half.
  auto at = [&](double theta, double r, double side) {
    const double rr = std::max(r, 0.0) * radius;
    return std::array<double, 2>{cx + side * rr * std::sin(theta), cy + rr * std::cos(theta)};
  };
  const Rgb grid{0.8f, 0.8f, 0.8f}, blue{0.1f, 0.3f, 0.9f}, red{0.85f, 0.1f, 0.1f};
  for (double level : {0.25, 0.5, 0.75, 1.0})
    for (int i = 0; i < 720; ++i) {
      const auto a = at(i * 0.5 * deg, level, 1), b = at((i + 1) * 0.5 * deg, level, 1);
      canvas.line(a[0], a[1], b[0], b[1], 1.0, grid);
    }
  for (int k = 0; k < 12; ++k) {
    const auto e = at(k * 30 * deg, 1.0, 1);
    canvas.line(cx, cy, e[0], e[1], 1.0, grid);
  }
  // The fit, in units of the peak (zero outside the piece of a compact fit).
  auto value = [&](double theta) { return evaluate_fit(fit, std::cos(theta)) / fit.peak; };
  for (double side : {1.0, -1.0}) {
    auto prev = at(0, value(0), side);
    for (int i = 1; i <= 1440; ++i) {
      const double theta = i * (180.0 / 1440) * deg;
      const auto p = at(theta, value(theta), side);
      canvas.line(prev[0], prev[1], p[0], p[1], 2.0, red);
      prev = p;
    }
    for (std::size_t j = 0; j < profile.theta_deg.size(); ++j) {
      const auto p = at(profile.theta_deg[j] * deg, profile.value[j] / fit.peak, side);
      canvas.disk(p[0], p[1], 2.5, blue);
    }
  }
  canvas.write(path);
}

}  // namespace haze::fit
