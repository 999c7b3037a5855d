// The Legendre fit with Ceres (the only translation unit of haze that includes Ceres and Eigen).
// The model, objective, positivity penalty, lift and order search are documented in
// haze/fit/fit.hpp.
#include "haze/fit/fit.hpp"

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/gauss_legendre.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <stdexcept>

namespace haze::fit {

double legendre_series(const std::vector<double>& c, double x) {
  // Clenshaw: b_k = c_k + α_k(x) b_{k+1} + β_{k+1} b_{k+2}, α_k = (2k+1)x/(k+1), β_k = −k/(k+1).
  double b1 = 0, b2 = 0;
  for (int k = static_cast<int>(c.size()) - 1; k >= 0; --k) {
    const double alpha = (2.0 * k + 1.0) * x / (k + 1.0);
    const double beta = -(k + 1.0) / (k + 2.0);
    const double b0 = c[static_cast<std::size_t>(k)] + alpha * b1 + beta * b2;
    b2 = b1;
    b1 = b0;
  }
  return b1;
}

namespace {

constexpr double pi = std::numbers::pi;

// P_1(x)..P_N(x) into out[0..N-1] by the three-term recurrence.
void legendre_row(int n, double x, double* out) {
  double p0 = 1.0, p1 = x;
  for (int k = 1; k <= n; ++k) {
    out[k - 1] = p1;
    const double p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
    p0 = p1;
    p1 = p2;
  }
}

// One residual a·(offset + Σ_n row_n u_n); with `hinge`, min(0, ·) of it (a negative-value
// penalty). The parameter block is u = (S/peak)·(c_1..c_N).
class RowCost final : public ceres::CostFunction {
 public:
  RowCost(const double* row, int n, double offset, double a, bool hinge)
      : m_row(row), m_n(n), m_offset(offset), m_a(a), m_hinge(hinge) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(n);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double* u = parameters[0];
    double v = m_offset;
    for (int i = 0; i < m_n; ++i) v += m_row[i] * u[i];
    const bool active = !m_hinge || v < 0;
    residuals[0] = active ? m_a * v : 0.0;
    if (jacobians && jacobians[0])
      for (int i = 0; i < m_n; ++i) jacobians[0][i] = active ? m_a * m_row[i] : 0.0;
    return true;
  }

 private:
  const double* m_row;
  int m_n;
  double m_offset, m_a;
  bool m_hinge;
};

// g(θ) = s + Σ u_n P_n(cos θ), the fit in units of the peak.
struct Series {
  double s;
  std::vector<double> u;
  std::vector<double> coefficients() const {
    std::vector<double> c(u.size() + 1);
    c[0] = s;
    std::copy(u.begin(), u.end(), c.begin() + 1);
    return c;
  }
};

// Minimum of g on [−1, 1]: a grid of 64(N+1)+1 points uniform in θ, then golden-section search
// on the two intervals around each grid-local minimum that lies within 1e-3 of the lowest.
double minimum(const Series& g, std::vector<double>* negative_x = nullptr) {
  const int n = static_cast<int>(g.u.size());
  const int m = 64 * (n + 1);
  std::vector<double> c(g.u.size() + 1);
  c[0] = g.s;
  std::copy(g.u.begin(), g.u.end(), c.begin() + 1);
  std::vector<double> v(static_cast<std::size_t>(m) + 1);
  for (int k = 0; k <= m; ++k) v[static_cast<std::size_t>(k)] = legendre_series(c, std::cos(pi * k / m));
  double best = *std::min_element(v.begin(), v.end());
  const double threshold = best + 1e-3;
  for (int k = 0; k <= m; ++k) {
    const double here = v[static_cast<std::size_t>(k)];
    const bool local = (k == 0 || here <= v[static_cast<std::size_t>(k - 1)]) &&
                       (k == m || here <= v[static_cast<std::size_t>(k + 1)]);
    if (!local || here > threshold) continue;
    double a = pi * std::max(0, k - 1) / m, b = pi * std::min(m, k + 1) / m;
    const double r = (std::sqrt(5.0) - 1.0) / 2.0;
    double x1 = b - r * (b - a), x2 = a + r * (b - a);
    double f1 = legendre_series(c, std::cos(x1)), f2 = legendre_series(c, std::cos(x2));
    for (int it = 0; it < 60; ++it) {
      if (f1 < f2) { b = x2; x2 = x1; f2 = f1; x1 = b - r * (b - a); f1 = legendre_series(c, std::cos(x1)); }
      else { a = x1; x1 = x2; f1 = f2; x2 = a + r * (b - a); f2 = legendre_series(c, std::cos(x2)); }
    }
    best = std::min({best, f1, f2});
    if (negative_x && std::min(f1, f2) < 0) negative_x->push_back(std::cos(f1 < f2 ? x1 : x2));
  }
  return best;
}

struct Prepared {
  std::vector<double> x, y, w;  // nodes in the fit's variable, values / peak, weights / 4π
  std::vector<char> measured;
  double s = 0;                  // the fixed constant term m_0 / peak
  double peak = 0, integral = 0; // peak value, Σ w y (original units)
  double from = -1, to = 1;      // the piece in cos θ (the whole range for fit_legendre)
  double outside_se = 0;         // Σ (y/peak)² over the measured nodes outside the piece
  std::size_t measured_total = 0;// measured nodes, inside the piece or not
};

// The nodes of p inside [from, to] (in cos θ), mapped to t = (2x − from − to)/(to − from); the
// constant term fixed so that 2π (to − from) S = Σ_j w_j y_j (the whole table's integral).
Prepared prepare(const SymmetricProfile& p, double from, double to) {
  const std::size_t m = p.theta_deg.size();
  if (m < 2 || p.value.size() != m || p.measured.size() != m)
    throw std::invalid_argument("fit_legendre: the profile needs at least 2 nodes");
  Prepared d;
  d.from = from;
  d.to = to;
  const std::vector<double> w = solid_angle_weights(p);
  d.peak = *std::max_element(p.value.begin(), p.value.end());
  for (std::size_t j = 0; j < m; ++j) d.integral += w[j] * p.value[j];
  if (!(d.peak > 0) || !(d.integral > 0)) throw std::invalid_argument("fit_legendre: the profile is zero everywhere");
  const bool full = from == -1 && to == 1;
  for (std::size_t j = 0; j < m; ++j) {
    const double x = p.theta_deg[j] == 90.0 && !full ? 0.0 : std::cos(p.theta_deg[j] * pi / 180.0);
    if (p.measured[j]) ++d.measured_total;
    if (!full && (x < from - 1e-12 || x > to + 1e-12)) {
      if (p.measured[j]) d.outside_se += (p.value[j] / d.peak) * (p.value[j] / d.peak);
      continue;
    }
    d.x.push_back(full ? x : std::clamp((2 * x - from - to) / (to - from), -1.0, 1.0));
    d.y.push_back(p.value[j] / d.peak);
    d.w.push_back(w[j] / (4 * pi));
    d.measured.push_back(p.measured[j]);
  }
  d.s = d.integral / (2 * pi * (to - from)) / d.peak;
  return d;
}

struct OrderFit {
  Series g;
  double min_before_lift = 0;
  double rms = 0;
};

// Relative RMS over the measured nodes of g.
double measured_rms(const Prepared& d, const Series& g) {
  double se = 0;
  std::size_t count = 0;
  const std::vector<double> c = g.coefficients();
  for (std::size_t j = 0; j < d.x.size(); ++j)
    if (d.measured[j]) {
      const double e = legendre_series(c, d.x[j]) - d.y[j];
      se += e * e;
      ++count;
    }
  se += d.outside_se;
  count = d.measured_total;
  return std::sqrt(se / static_cast<double>(std::max<std::size_t>(count, 1)));
}

OrderFit fit_order(const Prepared& d, int n, const FitOptions& o, bool least_squares_only = false) {
  OrderFit out;
  out.g.s = d.s;
  out.g.u.assign(static_cast<std::size_t>(n), 0.0);
  const std::size_t m = d.x.size();
  if (n > 0) {
    // Design rows P_1..P_N at the nodes.
    std::vector<double> rows(m * static_cast<std::size_t>(n));
    for (std::size_t j = 0; j < m; ++j) legendre_row(n, d.x[j], &rows[j * n]);
    // Start: weighted least squares with c_0 fixed (Eigen, column-pivoting QR).
    Eigen::MatrixXd a(m, n);
    Eigen::VectorXd rhs(m);
    for (std::size_t j = 0; j < m; ++j) {
      const double sw = std::sqrt(d.w[j]);
      for (int i = 0; i < n; ++i) a(static_cast<Eigen::Index>(j), i) = sw * rows[j * n + i];
      rhs(static_cast<Eigen::Index>(j)) = sw * (d.y[j] - d.s);
    }
    const Eigen::VectorXd u0 = a.colPivHouseholderQr().solve(rhs);
    for (int i = 0; i < n; ++i) out.g.u[static_cast<std::size_t>(i)] = u0(i);
    if (least_squares_only) {
      out.rms = measured_rms(d, out.g);
      return out;
    }

    // Penalty grid uniform in θ.
    const int k_grid = std::max(512, 8 * (n + 1));
    std::vector<double> hinge_rows(static_cast<std::size_t>(k_grid + 1) * n);
    std::vector<double> hinge_x(static_cast<std::size_t>(k_grid) + 1);
    for (int k = 0; k <= k_grid; ++k) {
      hinge_x[static_cast<std::size_t>(k)] = std::cos(pi * k / k_grid);
      legendre_row(n, hinge_x[static_cast<std::size_t>(k)], &hinge_rows[static_cast<std::size_t>(k) * n]);
    }
    std::vector<char> active(static_cast<std::size_t>(k_grid) + 1, 0);
    // Exchange points: the located minima where f < 0, added to the penalty at every stage.
    std::vector<std::vector<double>> extra_rows;
    double lambda = 1e2;
    for (int stage = 0; stage < 8; ++stage, lambda = std::min(lambda * 1e2, 1e10)) {
      const std::vector<double> c = out.g.coefficients();
      for (int k = 0; k <= k_grid; ++k)
        if (legendre_series(c, hinge_x[static_cast<std::size_t>(k)]) < 0) active[static_cast<std::size_t>(k)] = 1;
      ceres::Problem problem;
      double* u = out.g.u.data();
      for (std::size_t j = 0; j < m; ++j) {
        if (o.robust) {
          problem.AddResidualBlock(new RowCost(&rows[j * n], n, d.s - d.y[j], 1.0, false),
                                   new ceres::ScaledLoss(new ceres::HuberLoss(o.robust_scale), d.w[j],
                                                         ceres::TAKE_OWNERSHIP),
                                   u);
        } else {
          problem.AddResidualBlock(new RowCost(&rows[j * n], n, d.s - d.y[j], std::sqrt(d.w[j]), false),
                                   nullptr, u);
        }
      }
      const double a_hinge = std::sqrt(lambda / (k_grid + 1));
      for (int k = 0; k <= k_grid; ++k)
        if (active[static_cast<std::size_t>(k)])
          problem.AddResidualBlock(new RowCost(&hinge_rows[static_cast<std::size_t>(k) * n], n, d.s, a_hinge, true),
                                   nullptr, u);
      for (const std::vector<double>& row : extra_rows)
        problem.AddResidualBlock(new RowCost(row.data(), n, d.s, a_hinge, true), nullptr, u);
      ceres::Solver::Options so;
      so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
      so.minimizer_type = ceres::TRUST_REGION;
      so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
      so.max_num_iterations = 200;
      so.function_tolerance = 1e-15;
      so.gradient_tolerance = 1e-16;
      so.parameter_tolerance = 1e-14;
      so.logging_type = ceres::SILENT;
      so.minimizer_progress_to_stdout = false;
      so.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(so, &problem, &summary);
      std::vector<double> negative;
      if (minimum(out.g, &negative) >= -1e-7) break;
      for (double x : negative) {
        extra_rows.emplace_back(static_cast<std::size_t>(n));
        legendre_row(n, x, extra_rows.back().data());
      }
    }
  }
  out.min_before_lift = minimum(out.g);
  // Flux-preserving lift of any remaining negative minimum.
  if (out.min_before_lift < 0) {
    const double lift = -out.min_before_lift * (1 + 1e-9) + 1e-15;
    const double alpha = d.s / (d.s + lift);
    for (double& v : out.g.u) v *= alpha;
  }
  out.rms = measured_rms(d, out.g);
  return out;
}

// The order search of fit.hpp on prepared data: fills r.order, r.met_tolerance and
// r.orders_tried and returns the chosen order's fit.
OrderFit search_order(const Prepared& d, const FitOptions& o, FitResult& r) {
  const int cap = static_cast<int>(d.x.size()) - 1;
  if (o.order > cap)
    throw std::invalid_argument("fit_legendre: order " + std::to_string(o.order) + " needs more than the profile's " +
                                std::to_string(d.x.size()) + " nodes");
  std::map<int, OrderFit> done;
  auto ok = [&](const OrderFit& f) { return f.rms <= o.tolerance && f.min_before_lift >= -o.min_tolerance; };
  auto run = [&](int n) -> const OrderFit& {
    auto it = done.find(n);
    if (it == done.end()) {
      it = done.emplace(n, fit_order(d, n, o)).first;
      r.orders_tried.push_back(n);
    }
    return it->second;
  };
  int chosen;
  if (o.order >= 0) {
    chosen = o.order;
    r.met_tolerance = ok(run(chosen));
  } else {
    const int top = std::max(0, std::min(o.max_order, cap));
    // Bracket with the plain least-squares fits (no Ceres, no constraint): the smallest order n0
    // whose least-squares RMS meets the tolerance, by doubling and bisection.
    auto ls_ok = [&](int n) { return fit_order(d, n, o, true).rms <= o.tolerance; };
    int n0 = top;
    {
      int lo = -1, hi = -1;
      for (int n = 0;; n = n == 0 ? 1 : 2 * n) {
        n = std::min(n, top);
        if (ls_ok(n)) { hi = n; break; }
        lo = n;
        if (n == top) break;
      }
      if (hi >= 0) {
        while (hi - lo > 1) {
          const int mid = (lo + hi) / 2;
          if (ls_ok(mid)) hi = mid; else lo = mid;
        }
        n0 = hi;
      }
    }
    // The constrained search: n0 − 1 must fail (else search below from 0), then step up from n0
    // by doubling increments until a pass, then bisect.
    int fail = -1, pass = -1;
    if (n0 > 0 && ok(run(n0 - 1))) {
      for (int n = 0;; n = n == 0 ? 1 : 2 * n) {
        n = std::min(n, n0 - 1);
        if (ok(run(n))) { pass = n; break; }
        fail = n;
      }
    } else {
      fail = n0 - 1;
      for (int step = 0;; step = step == 0 ? 1 : 2 * step) {
        const int n = std::min(n0 + step, top);
        if (ok(run(n))) { pass = n; break; }
        fail = n;
        if (n == top) break;
      }
    }
    if (pass < 0) {
      chosen = top;
    } else {
      while (pass - fail > 1) {
        const int mid = (pass + fail) / 2;
        if (ok(run(mid))) pass = mid; else fail = mid;
      }
      chosen = pass;
      r.met_tolerance = true;
    }
  }
  r.order = chosen;
  return run(chosen);
}

}  // namespace

FitResult fit_legendre(const SymmetricProfile& p, const FitOptions& o) {
  const Prepared d = prepare(p, -1, 1);
  const std::size_t m = d.x.size();
  FitResult r;
  const OrderFit f = search_order(d, o, r);
  const int chosen = r.order;
  r.legendre.assign(static_cast<std::size_t>(chosen) + 1, 1.0);
  for (int i = 0; i < chosen; ++i) r.legendre[static_cast<std::size_t>(i) + 1] = f.g.u[static_cast<std::size_t>(i)] / d.s;
  r.scale = d.s * d.peak;
  r.peak = d.peak;
  r.data_integral = d.integral;
  r.weight_rule = weight_rule_name(p);
  r.rms_error = f.rms;
  const std::vector<double> fc = f.g.coefficients();
  double swe = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const double e = legendre_series(fc, d.x[j]) - d.y[j];
    r.max_error = std::max(r.max_error, std::fabs(e));
    swe += d.w[j] * e * e;
  }
  r.rms_error_sphere = std::sqrt(swe);
  // The fit's flux computed independently of c_0: Gauss–Legendre quadrature of f over x with
  // q = N/2 + 2 nodes (exact for the degree-N polynomial), times 2π.
  {
    const int q = chosen / 2 + 2;
    std::vector<double> gx, gw;
    airlight::gauss_legendre_rule(q, gx, gw);
    double integral = 0;
    for (int i = 0; i < q; ++i) integral += gw[i] * legendre_series(fc, gx[i]);
    r.flux_error = (2 * pi * integral * d.peak - d.integral) / d.integral;
  }
  r.min_before_lift = f.min_before_lift;
  r.min_over_peak = minimum(f.g);
  return r;
}

std::vector<double> legendre_change_of_variable(const std::vector<double>& m, double a, double b) {
  const std::size_t n = m.size();
  if (n == 0) return {};
  const long double alpha = 2.0L / (static_cast<long double>(b) - a);
  const long double beta = -(static_cast<long double>(a) + b) / (static_cast<long double>(b) - a);
  // t·v for a Legendre vector v in x: t = αx + β, x P_k = ((k+1) P_{k+1} + k P_{k−1})/(2k+1).
  auto times_t = [&](const std::vector<long double>& v, int degree) {
    std::vector<long double> w(n, 0.0L);
    for (int k = 0; k <= degree; ++k) {
      const long double vk = v[static_cast<std::size_t>(k)];
      w[static_cast<std::size_t>(k)] += beta * vk;
      if (k + 1 < static_cast<int>(n)) w[static_cast<std::size_t>(k) + 1] += alpha * vk * (k + 1) / (2 * k + 1);
      if (k > 0) w[static_cast<std::size_t>(k) - 1] += alpha * vk * k / (2 * k + 1);
    }
    return w;
  };
  // P_j(t) as vectors q_j in x by P_{j+1} = ((2j+1) t P_j − j P_{j−1})/(j+1); out = Σ m_j q_j.
  std::vector<long double> prev(n, 0.0L), cur(n, 0.0L), out(n, 0.0L);
  cur[0] = 1.0L;
  for (std::size_t j = 0; j < n; ++j) {
    for (std::size_t k = 0; k <= j; ++k) out[k] += m[j] * cur[k];
    if (j + 1 == n) break;
    std::vector<long double> next = times_t(cur, static_cast<int>(j));
    for (std::size_t k = 0; k < n; ++k) next[k] = ((2.0L * j + 1) * next[k] - j * prev[k]) / (j + 1.0L);
    prev = std::move(cur);
    cur = std::move(next);
  }
  return std::vector<double>(out.begin(), out.end());
}

double evaluate_fit(const FitResult& fit, double x) {
  if (fit.compact && (x < fit.piece_from || x > fit.piece_to)) return 0.0;
  return fit.scale * legendre_series(fit.legendre, x);
}

FitResult fit_compact(const SymmetricProfile& p, const FitOptions& o, const CompactOptions& c) {
  const std::size_t m = p.theta_deg.size();
  if (m < 2 || p.value.size() != m) throw std::invalid_argument("fit_legendre: the profile needs at least 2 nodes");
  // The piece: the nodes above the threshold, one more node at each end.
  const double peak = *std::max_element(p.value.begin(), p.value.end());
  const double threshold = c.cutoff_fraction * peak;
  std::size_t first = 0, last = m - 1;
  while (first < m && !(p.value[first] > threshold)) ++first;
  while (last > first && !(p.value[last] > threshold)) --last;
  if (first == m) throw std::invalid_argument("fit_legendre: the profile is zero everywhere");
  const std::size_t lo = first > 0 ? first - 1 : 0, hi = std::min(last + 1, m - 1);
  // cos 90° rounds to 6e-17: the horizon is the plane ς = 0 exactly.
  auto cosine = [](double deg) { return deg == 90.0 ? 0.0 : std::cos(deg * pi / 180.0); };
  const double to = lo == 0 ? 1.0 : cosine(p.theta_deg[lo]);
  const double from = hi == m - 1 ? -1.0 : cosine(p.theta_deg[hi]);
  const Prepared d = prepare(p, from, to);

  FitResult r;
  const OrderFit f = search_order(d, o, r);
  r.compact = true;
  r.piece_from = from;
  r.piece_to = to;
  r.peak = d.peak;
  r.data_integral = d.integral;
  r.weight_rule = weight_rule_name(p);
  r.min_before_lift = f.min_before_lift;
  // In units of the mean intensity S = Σ w y / 4π: D(x) = Σ m_n P_n(t) = Σ c_n P_n(x).
  const double mean = d.integral / (4 * pi);
  r.scale = mean;
  const std::vector<double> g = f.g.coefficients();
  for (double v : g) r.legendre_mapped.push_back(v * d.peak / mean);
  r.legendre = legendre_change_of_variable(r.legendre_mapped, from, to);

  // Every error of the converted series, evaluated as airlight evaluates it.
  const airlight::CosinePolynomial poly = airlight::CosinePolynomial::from_legendre(r.legendre);
  const double unit = mean / d.peak;  // D → value / peak
  auto fit_at = [&](double x) { return x < from || x > to ? 0.0 : unit * poly(x); };
  const std::vector<double> w = solid_angle_weights(p);
  double se = 0, swe = 0;
  std::size_t count = 0;
  for (std::size_t j = 0; j < m; ++j) {
    const double x = std::cos(p.theta_deg[j] * pi / 180.0);
    const double e = fit_at(x) - p.value[j] / d.peak;
    r.max_error = std::max(r.max_error, std::fabs(e));
    swe += w[j] / (4 * pi) * e * e;
    if (p.measured[j]) {
      se += e * e;
      ++count;
    }
  }
  r.rms_error = std::sqrt(se / static_cast<double>(std::max<std::size_t>(count, 1)));
  r.rms_error_sphere = std::sqrt(swe);
  r.met_tolerance = r.met_tolerance && r.rms_error <= o.tolerance * (1 + 1e-9);
  {
    // Flux of the piece: Gauss–Legendre on [from, to] (exact for the degree), times 2π.
    const int q = r.order / 2 + 2;
    std::vector<double> gx, gw;
    airlight::gauss_legendre_rule(q, gx, gw);
    double integral = 0;
    for (int i = 0; i < q; ++i) integral += gw[i] * poly(0.5 * (from + to) + 0.5 * (to - from) * gx[i]);
    integral *= 0.5 * (to - from);
    r.flux_error = (2 * pi * integral * mean - d.integral) / d.integral;
  }
  {
    // Minimum on the piece and the cost of the change of variable: a grid of 64(N+1)+1 points
    // uniform in arccos t.
    const int k_max = 64 * (r.order + 1);
    double lowest = 1e300;
    for (int k = 0; k <= k_max; ++k) {
      const double t = std::cos(pi * k / k_max);
      const double x = std::clamp(0.5 * (from + to) + 0.5 * (to - from) * t, from, to);
      const double v = unit * poly(x);
      lowest = std::min(lowest, v);
      r.conversion_error = std::max(r.conversion_error, std::fabs(v - legendre_series(g, t)));
    }
    r.min_over_peak = std::min(lowest, minimum(f.g));
  }
  r.met_tolerance = r.met_tolerance && r.conversion_error <= c.max_conversion_error &&
                    r.min_over_peak >= -o.min_tolerance;
  return r;
}

}  // namespace haze::fit
