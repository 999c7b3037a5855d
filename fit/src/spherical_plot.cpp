// The plot of a spherical (asymmetric) fit: polar curves of several C-planes, data against fit,
// and a false-colour map of the fit error over (C, γ). Text is drawn with a 5×7 bitmap font
// (upper case, digits and a few signs), so the module needs nothing beyond the image writer.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "haze/fit/plot.hpp"
#include "haze/images/plugin.hpp"

namespace haze::fit {

namespace {

using Rgb = std::array<float, 3>;

// 5×7 glyphs, one byte a row, bit 4 the leftmost column.
struct Glyph {
  char c;
  unsigned char rows[7];
};
constexpr Glyph kFont[] = {
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},                {',', {0, 0, 0, 0, 0x0C, 0x04, 0x08}},
    {'-', {0, 0, 0, 0x1F, 0, 0, 0}},                   {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},
    {'=', {0, 0, 0x1F, 0, 0x1F, 0, 0}},                {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'/', {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0}},       {':', {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}}, {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'_', {0, 0, 0, 0, 0, 0, 0x1F}},
};

class Canvas {
 public:
  Canvas(int w, int h) : m_w(w), m_h(h), m_pixels(static_cast<std::size_t>(w) * h * 3, 1.0f) {}

  void blend(int px, int py, const Rgb& c, float a) {
    if (px < 0 || py < 0 || px >= m_w || py >= m_h || a <= 0) return;
    float* p = &m_pixels[(static_cast<std::size_t>(py) * m_w + px) * 3];
    for (int k = 0; k < 3; ++k) p[k] = p[k] * (1 - a) + c[k] * a;
  }
  void disk(double x, double y, double r, const Rgb& c) {
    for (int py = static_cast<int>(std::floor(y - r - 1)); py <= static_cast<int>(std::ceil(y + r + 1)); ++py)
      for (int px = static_cast<int>(std::floor(x - r - 1)); px <= static_cast<int>(std::ceil(x + r + 1)); ++px)
        blend(px, py, c, static_cast<float>(std::clamp(r + 0.5 - std::hypot(px + 0.5 - x, py + 0.5 - y), 0.0, 1.0)));
  }
  void line(double xa, double ya, double xb, double yb, double width, const Rgb& c) {
    const int steps = std::max(1, static_cast<int>(std::ceil(std::hypot(xb - xa, yb - ya) / 0.5)));
    for (int i = 0; i <= steps; ++i) {
      const double t = static_cast<double>(i) / steps;
      disk(xa + t * (xb - xa), ya + t * (yb - ya), width / 2, c);
    }
  }
  void rect(int x0, int y0, int x1, int y1, const Rgb& c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) blend(x, y, c, 1);
  }
  // Text with its top-left corner at (x, y), each font pixel `s` × `s`; lower case is drawn as
  // upper case, unknown characters as blanks. Returns the width drawn.
  int text(int x, int y, const std::string& str, int s, const Rgb& c) {
    int cx = x;
    for (char ch : str) {
      const char u = (ch >= 'a' && ch <= 'z') ? static_cast<char>(ch - 'a' + 'A') : ch;
      for (const Glyph& g : kFont)
        if (g.c == u)
          for (int r = 0; r < 7; ++r)
            for (int col = 0; col < 5; ++col)
              if (g.rows[r] & (0x10 >> col)) rect(cx + col * s, y + r * s, cx + (col + 1) * s, y + (r + 1) * s, c);
      cx += 6 * s;
    }
    return cx - x;
  }
  static int text_width(const std::string& str, int s) { return static_cast<int>(str.size()) * 6 * s; }

  void write(const std::string& path) const {
    std::vector<unsigned char> bytes(m_pixels.size());
    for (std::size_t i = 0; i < bytes.size(); ++i)
      bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(m_pixels[i], 0.0f, 1.0f) * 255.0f));
    haze::images::WriteRequest r;
    r.width = m_w;
    r.height = m_h;
    r.bytes = bytes.data();
    const std::string error = haze::images::images().write(path, r);
    if (!error.empty()) throw std::runtime_error("cannot write plot " + path + ": " + error);
  }

 private:
  int m_w, m_h;
  std::vector<float> m_pixels;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Diverging colour: blue (−1) through white (0) to red (+1).
Rgb diverging(double t) {
  t = std::clamp(t, -1.0, 1.0);
  const Rgb lo{0.13f, 0.3f, 0.85f}, hi{0.85f, 0.12f, 0.1f}, mid{1, 1, 1};
  const Rgb& e = t < 0 ? lo : hi;
  const float a = static_cast<float>(std::abs(t));
  return {mid[0] * (1 - a) + e[0] * a, mid[1] * (1 - a) + e[1] * a, mid[2] * (1 - a) + e[2] * a};
}

std::size_t nearest_plane(const SphereGrid& g, double c) {
  std::size_t best = 0;
  double d = 1e300;
  for (std::size_t i = 0; i < g.c_deg.size(); ++i) {
    double e = std::fabs(std::remainder(g.c_deg[i] - c, 360.0));
    if (e < d) {
      d = e;
      best = i;
    }
  }
  return best;
}

}  // namespace

void write_spherical_plot(const std::string& path, const SphereGrid& g, const SphericalFitResult& fit,
                          const std::string& title) {
  const int W = 1700, H = 900;
  Canvas cv(W, H);
  const Rgb black{0, 0, 0}, grey{0.8f, 0.8f, 0.8f}, dark{0.35f, 0.35f, 0.35f};
  const double deg = std::numbers::pi / 180;
  const char* plane_name = g.type == PhotometricType::b ? "V=" : g.type == PhotometricType::a ? "H=" : "C=";
  // Title: file, degree and errors.
  cv.text(30, 20, title, 3, black);
  cv.text(30, 52,
          "SPHERICAL DEGREE " + std::to_string(fit.degree) + ", RMS " + fmt("%.2f", 100 * fit.rms_error) + "%, MAX " +
              fmt("%.2f", 100 * fit.max_error) + "% OF PEAK " + fmt("%.0f", fit.peak) + " CD, MIN/PEAK BEFORE LIFT " +
              fmt("%.1e", fit.min_before_lift),
          2, black);

  // Left: polar curves of up to three plane pairs (C, C + 180).
  const double cx = 430, cy = 540, R = 290;
  std::vector<double> wanted{0, 90};
  {
    // The plane of the peak, if not one of those.
    std::size_t pi = 0;
    double pv = -1;
    for (std::size_t i = 0; i < g.c_deg.size(); ++i)
      for (double v : g.value[i])
        if (v > pv) {
          pv = v;
          pi = i;
        }
    const double c = std::fmod(g.c_deg[pi], 180.0);
    if (std::fabs(c) > 5 && std::fabs(c - 90) > 5) wanted.push_back(c);
    else wanted.push_back(45);
  }
  const Rgb colours[3] = {{0.1f, 0.3f, 0.9f}, {0.1f, 0.6f, 0.2f}, {0.9f, 0.5f, 0.05f}};
  for (double level : {0.25, 0.5, 0.75, 1.0}) {
    for (int i = 0; i < 720; ++i) {
      const double a0 = i * 0.5 * deg, a1 = (i + 1) * 0.5 * deg;
      cv.line(cx + level * R * std::sin(a0), cy + level * R * std::cos(a0), cx + level * R * std::sin(a1),
              cy + level * R * std::cos(a1), 1.0, grey);
    }
    const std::string label = fmt("%.0f", level * fit.peak) + " CD";
    cv.text(static_cast<int>(cx + 4), static_cast<int>(cy - level * R - 16), label, 2, dark);
  }
  for (int k = 0; k < 12; ++k) cv.line(cx, cy, cx + R * std::sin(k * 30 * deg), cy + R * std::cos(k * 30 * deg), 1.0, grey);
  cv.text(static_cast<int>(cx - 40), static_cast<int>(cy + R + 10), "GAMMA 0", 2, dark);
  cv.text(static_cast<int>(cx - 50), static_cast<int>(cy - R - 40), "GAMMA 180", 2, dark);
  cv.text(static_cast<int>(cx + R + 8), static_cast<int>(cy - 7), "90", 2, dark);
  cv.text(static_cast<int>(cx - R - 32), static_cast<int>(cy - 7), "90", 2, dark);
  for (std::size_t k = 0; k < wanted.size(); ++k) {
    for (int side : {1, -1}) {
      const double c = wanted[k] + (side < 0 ? 180 : 0);
      const std::size_t i = nearest_plane(g, c);
      const double cc = g.c_deg[i];
      // Fit along the plane.
      double px = 0, py = 0;
      for (int s = 0; s <= 720; ++s) {
        const double gam = 180.0 * s / 720;
        const double v = std::max(0.0, fit.scale * fit.shape(grid_direction(g.type, cc, gam)) / fit.peak);
        const double x = cx + side * v * R * std::sin(gam * deg), y = cy + v * R * std::cos(gam * deg);
        if (s > 0) cv.line(px, py, x, y, 2.0, colours[k]);
        px = x;
        py = y;
      }
      for (std::size_t j = 0; j < g.gamma_deg.size(); ++j) {
        if (!g.gamma_measured[j] || !g.plane_measured[i]) continue;
        const double v = g.value[i][j] / fit.peak, gam = g.gamma_deg[j] * deg;
        cv.disk(cx + side * v * R * std::sin(gam), cy + v * R * std::cos(gam), 3.0, colours[k]);
      }
    }
  }
  // Legend.
  int ly = 96;
  cv.text(30, ly, "RIGHT: PLANE, LEFT: PLANE + 180", 2, black);
  ly += 24;
  cv.text(30, ly, "DOTS: MEASURED, LINES: FIT", 2, black);
  for (std::size_t k = 0; k < wanted.size(); ++k) {
    ly += 24;
    cv.line(34, ly + 7, 74, ly + 7, 3.0, colours[k]);
    cv.disk(54, ly + 7, 4, colours[k]);
    const std::size_t i = nearest_plane(g, wanted[k]), o = nearest_plane(g, wanted[k] + 180);
    cv.text(84, ly, std::string(plane_name) + fmt("%g", g.c_deg[i]) + " / " + fmt("%g", g.c_deg[o]), 2, black);
  }

  // Right: the error (fit − data)/peak over (C, γ), nearest grid node per pixel.
  const int mx0 = 960, my0 = 150, mw = 600, mh = 600;
  const double emax = std::max(fit.max_error, 1e-12);
  std::vector<std::vector<double>> err(g.c_deg.size(), std::vector<double>(g.gamma_deg.size()));
  for (std::size_t i = 0; i < g.c_deg.size(); ++i)
    for (std::size_t j = 0; j < g.gamma_deg.size(); ++j)
      err[i][j] = (fit.scale * fit.shape(grid_direction(g.type, g.c_deg[i], g.gamma_deg[j])) - g.value[i][j]) / fit.peak;
  std::vector<std::size_t> col_plane(mw), row_gamma(mh);
  for (int x = 0; x < mw; ++x) col_plane[x] = nearest_plane(g, 360.0 * (x + 0.5) / mw);
  for (int y = 0; y < mh; ++y) {
    const double gam = 180.0 * (y + 0.5) / mh;
    std::size_t best = 0;
    for (std::size_t j = 1; j < g.gamma_deg.size(); ++j)
      if (std::fabs(g.gamma_deg[j] - gam) < std::fabs(g.gamma_deg[best] - gam)) best = j;
    row_gamma[y] = best;
  }
  for (int y = 0; y < mh; ++y)
    for (int x = 0; x < mw; ++x) cv.blend(mx0 + x, my0 + y, diverging(err[col_plane[x]][row_gamma[y]] / emax), 1);
  cv.line(mx0, my0, mx0 + mw, my0, 1, black);
  cv.line(mx0, my0 + mh, mx0 + mw, my0 + mh, 1, black);
  cv.line(mx0, my0, mx0, my0 + mh, 1, black);
  cv.line(mx0 + mw, my0, mx0 + mw, my0 + mh, 1, black);
  for (int c = 0; c <= 360; c += 90) {
    const int x = mx0 + mw * c / 360;
    cv.line(x, my0 + mh, x, my0 + mh + 8, 1, black);
    const std::string s = std::to_string(c);
    cv.text(x - Canvas::text_width(s, 2) / 2, my0 + mh + 14, s, 2, black);
  }
  for (int gm = 0; gm <= 180; gm += 45) {
    const int y = my0 + mh * gm / 180;
    cv.line(mx0 - 8, y, mx0, y, 1, black);
    const std::string s = std::to_string(gm);
    cv.text(mx0 - 14 - Canvas::text_width(s, 2), y - 7, s, 2, black);
  }
  const std::string xlabel = std::string(plane_name[0] == 'C' ? "C" : plane_name[0] == 'V' ? "PLANE V" : "PLANE H") + " (DEG)";
  cv.text(mx0 + mw / 2 - Canvas::text_width(xlabel, 2) / 2, my0 + mh + 40, xlabel, 2, black);
  cv.text(mx0 - 130, my0 - 30, g.type == PhotometricType::c ? "GAMMA (DEG)" : "90 - H OR V (DEG)", 2, black);
  cv.text(mx0, my0 - 60, "FIT - DATA, % OF PEAK", 2, black);
  // Colour bar.
  const int bx = mx0 + mw + 30;
  for (int y = 0; y < mh; ++y) cv.rect(bx, my0 + y, bx + 24, my0 + y + 1, diverging(1 - 2.0 * (y + 0.5) / mh));
  cv.text(bx + 30, my0 - 4, fmt("+%.2f", 100 * emax), 2, black);
  cv.text(bx + 30, my0 + mh / 2 - 7, "0", 2, black);
  cv.text(bx + 30, my0 + mh - 10, fmt("-%.2f", 100 * emax), 2, black);
  cv.write(path);
}

}  // namespace haze::fit
