// Sun et al. 2005's airlight model with its tabulated F(u, v) (declarations and the derivation
// in sun2005.hpp).
#include "haze/methods/sun2005.hpp"

#include "haze/airlight/gauss_legendre.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

#include "haze/methods/numerical.hpp"

namespace haze::methods {

using namespace haze::airlight;  // the integrand's types and special functions
namespace {

// ∫_a^b e^{-u tan ξ} dξ on a cell, 0 ≤ a < b ≤ π/2: 16-point Gauss–Legendre on each half.
// The integrand is smooth up to ξ = π/2, where every derivative vanishes for u > 0
// (e^{-u/ε} as ε = π/2 - ξ → 0); tan ξ is formed as cot(π/2 - ξ) from the distance to π/2.
double cell_integral(double u, double a, double b, const std::vector<double>& x,
                     const std::vector<double>& w) {
  double sum = 0;
  for (int half = 0; half < 2; ++half) {
    const double lo = a + half * 0.5 * (b - a), hi = half ? b : a + 0.5 * (b - a);
    const double c = 0.5 * (lo + hi), r = 0.5 * (hi - lo);
    double s = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const double eps = (M_PI / 2 - c) - r * x[k];  // π/2 - ξ
      const double t = eps > 0 ? std::cos(eps) / std::sin(eps) : INFINITY;
      s += w[k] * (u == 0 ? 1.0 : std::exp(-u * t));
    }
    sum += r * s;
  }
  return sum;
}

const std::vector<double>& rule(bool nodes) {
  const GaussLegendreRule& r = gauss_legendre(16);
  return nodes ? r.nodes : r.weights;
}

class Sun2005Method final : public SegmentMethod {
 public:
  explicit Sun2005Method(int n) : m_table(Sun2005Table::shared(n)) {}

  std::string name() const override {
    return m_table->size() == 512 ? "sun2005" : "sun2005:" + std::to_string(m_table->size());
  }

  std::string unsupported(const CosinePolynomial& phase,
                          const CosinePolynomial& distribution) const override {
    if (phase.order() == 0 && distribution.order() == 0) return {};
    return "sun2005 (Sun et al. 2005) models an isotropic phase function and an isotropic light "
           "only (got phase order " +
           std::to_string(phase.order()) + ", light order " + std::to_string(distribution.order()) + ")";
  }

  void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
               const CosinePolynomial& distribution) override {
    const std::string why = unsupported(phase, distribution);
    if (!why.empty()) throw std::invalid_argument(why);
    m_g = geometry;
    // Φ ≡ Φ_0, D ≡ D_0 (order-0 Legendre series: the constants themselves).
    m_scale = 2 * phase.legendre()[0] * distribution.legendre()[0];
  }

  double evaluate(double sigma_t, double t0, double t1) override {
    if (!(t1 > t0) || !(sigma_t >= 0)) return 0;
    const double H = sigma_t * m_g.h;
    // ξ = π/4 + θ/2 at both ends (Sun et al.'s upper limit; γ/2 at t = 0).
    const double xi_a = M_PI / 4 + 0.5 * std::atan(ray_light_u(m_g, t0));
    const double xi_b = std::isinf(t1) ? M_PI / 2 : M_PI / 4 + 0.5 * std::atan(ray_light_u(m_g, t1));
    const double diff = m_table->lookup(H, xi_b) - m_table->lookup(H, xi_a);
    // A0 of Sun et al. in the reduced form: 2 Φ_0 D_0 e^{-σt x_h}/h.
    const double a = m_scale * std::exp(-sigma_t * (m_g.x_h + m_g.x_h_lo)) / m_g.h * diff;
    return std::isfinite(a) ? a : 0.0;
  }

 private:
  std::shared_ptr<const Sun2005Table> m_table;
  RayLightGeometry m_g;
  double m_scale = 0;
};

}  // namespace

Sun2005Table::Sun2005Table(int n) : m_n(std::max(n, 2)) {
  m_du = u_max / (m_n - 1);
  m_dv = (M_PI / 2) / (m_n - 1);
  m_f.assign(static_cast<std::size_t>(m_n) * m_n, 0.0);
  const auto& x = rule(true);
  const auto& w = rule(false);
  for (int i = 0; i < m_n; ++i) {
    const double u = i * m_du;
    double acc = 0;  // F(u, v_0) = 0; cells accumulated along v
    for (int j = 1; j < m_n; ++j) {
      const double a = (j - 1) * m_dv, b = j == m_n - 1 ? M_PI / 2 : j * m_dv;
      acc += cell_integral(u, a, b, x, w);
      m_f[static_cast<std::size_t>(i) * m_n + j] = acc;
    }
  }
}

double Sun2005Table::lookup(double u, double v) const {
  u = std::max(u, 0.0);
  v = std::clamp(v, 0.0, M_PI / 2);
  const double fv = v / m_dv;
  const int j = std::min(static_cast<int>(fv), m_n - 2);
  const double sv = fv - j;
  const double fu = u / m_du;
  // Beyond u_max the last cell's bilinear form continues (linear extrapolation in u).
  const int i = std::min(static_cast<int>(std::min(fu, double(m_n))), m_n - 2);
  const double su = fu - i;
  auto at = [&](int ii, int jj) { return m_f[static_cast<std::size_t>(ii) * m_n + jj]; };
  const double f0 = at(i, j) + sv * (at(i, j + 1) - at(i, j));
  const double f1 = at(i + 1, j) + sv * (at(i + 1, j + 1) - at(i + 1, j));
  return f0 + su * (f1 - f0);
}

std::shared_ptr<const Sun2005Table> Sun2005Table::shared(int n) {
  static std::mutex mutex;
  static std::map<int, std::shared_ptr<const Sun2005Table>> tables;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& t = tables[n];
  if (!t) t = std::make_shared<const Sun2005Table>(n);
  return t;
}

double sun2005_f(double u, double v) {
  // The table's own rule on 4096 cells of [0, v]: exact to rounding for the tests' arguments.
  v = std::clamp(v, 0.0, M_PI / 2);
  const int cells = 4096;
  double sum = 0;
  for (int j = 0; j < cells; ++j)
    sum += cell_integral(u, v * j / cells, j == cells - 1 ? v : v * (j + 1) / cells, rule(true), rule(false));
  return sum;
}

std::unique_ptr<SegmentMethod> make_sun2005_method(int table_size) {
  return std::make_unique<Sun2005Method>(table_size);
}

}  // namespace haze::methods
