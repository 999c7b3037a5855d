// Gauss–Legendre nodes and weights (gauss_legendre.hpp).
#include "haze/airlight/gauss_legendre.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <mutex>

namespace haze::airlight {

void gauss_legendre_rule(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  n = std::max(n, 1);
  nodes.assign(n, 0.0);
  weights.assign(n, 0.0);
  // P_n'(x) = n (x P_n - P_{n-1}) / (x² - 1), with P_n and P_{n-1} by the three-term recurrence;
  // also returns P_n(x) through `pn`.
  auto derivative = [n](double x, double& pn) {
    double p0 = 1, p1 = x;
    for (int m = 2; m <= n; ++m) {
      const double p2 = ((2 * m - 1) * x * p1 - (m - 1) * p0) / m;
      p0 = p1;
      p1 = p2;
    }
    pn = p1;
    return n == 1 ? 1.0 : n * (x * p1 - p0) / (x * x - 1);
  };
  for (int i = 0; i < (n + 1) / 2; ++i) {
    // Tricomi's guess for the i-th largest root, then Newton on P_n.
    const double k = i + 1;
    double x = std::cos(M_PI * (k - 0.25) / (n + 0.5)) *
               (1 - (1 - 1.0 / n) / (8.0 * n * n));
    double pn = 0;
    for (int it = 0; it < 100; ++it) {
      const double d = derivative(x, pn);
      const double delta = pn / d;
      x -= delta;
      if (std::abs(delta) <= 1e-16 * std::abs(x) + 1e-300) break;
    }
    // The derivative at the converged node gives the weight.
    const double dp = derivative(x, pn);
    const double w = 2 / ((1 - x * x) * dp * dp);
    nodes[n - 1 - i] = x;
    nodes[i] = -x;
    weights[n - 1 - i] = w;
    weights[i] = w;
  }
  if (n % 2 == 1) nodes[n / 2] = 0;  // exact middle node
}

const GaussLegendreRule& gauss_legendre(int n) {
  constexpr int kMax = 256;
  n = std::clamp(n, 1, kMax);
  static std::array<std::once_flag, kMax + 1> once;
  static std::array<GaussLegendreRule, kMax + 1> rules;
  std::call_once(once[n], [n] { gauss_legendre_rule(n, rules[n].nodes, rules[n].weights); });
  return rules[n];
}

}  // namespace haze::airlight
