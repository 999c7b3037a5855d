// Graded and adaptive Gauss–Kronrod quadratures of the segment integral (quadrature.hpp).
//
// Variables. u = (t - x_h)/h, v = u + √(1+u²) (formed as 1/(√(1+u²) - u) for u < 0, so it
// keeps its relative precision toward the light's far side), φ = atan v, θ = 2φ - π/2. From v
// alone, with q = min(v, 1/v):
//   sin θ = ±(1 - q²)/(1 + q²) (the sign of v - 1),   cos θ = 2q/(1 + q²),
// both to a few ulps for every v in (0, ∞): no angle near ±π/2 is formed by subtraction.
// Every panel works in an offset from the segment's start (φ - φ_a, ρ - ln v_a, s = H(v - v_a)),
// so that v - v_a in the exponent never cancels (quadrature_nodes.hpp: tan's addition formula
// in φ, v_a expm1 in ρ), and the segment's own length v_b - v_a comes from t1 - t0 directly.
// Jacobians: dθ = 2 dφ = cos θ dρ = 2/(H (1 + v²)) ds.
#include "haze/methods/quadrature.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "haze/airlight/gauss_legendre.hpp"
#include "haze/airlight/simd.hpp"
#include "quadrature_nodes.hpp"

namespace haze::methods {

using airlight::CosinePolynomial;
using airlight::RayLightGeometry;

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// ---------------------------------------------------------------------------------------------
// Rules. Gauss–Legendre on [-1, 1] for n = 1..kMaxNodes and Gauss–Laguerre (weight e^{-s} on
// [0, ∞)) for n = 1..kMaxNodes, built once per process on first use.
// ---------------------------------------------------------------------------------------------

constexpr int kMaxNodes = 96;          // largest rule built
constexpr int kPieceNodes = 64;        // a finite panel needing more is split into pieces
constexpr int kMaxModelNodes = 4096;   // cap of the node-count model (total order ≤ 1024)

struct Rule {
  std::vector<double> x, w;
};

}  // namespace

// Newton with the recurrence (k+1) L_{k+1} = (2k+1-x) L_k - k L_{k-1} and L_n'(x) =
// n (L_n - L_{n-1}) / x, each root started from the previous roots' spacing. Tested against
// ∫ s^k e^{-s} ds = k! (tests/methods/test_quadrature.cpp).
void gauss_laguerre_rule(int n, std::vector<double>& nodes, std::vector<double>& weights) {
  n = std::max(n, 1);
  Rule r;
  r.x.assign(n, 0.0);
  r.w.assign(n, 0.0);
  auto laguerre = [n](double x, double& ln, double& lnm1) {
    double p0 = 1, p1 = 1 - x;
    if (n == 1) {
      ln = p1;
      lnm1 = p0;
      return;
    }
    for (int k = 1; k < n; ++k) {
      const double p2 = ((2 * k + 1 - x) * p1 - k * p0) / (k + 1);
      p0 = p1;
      p1 = p2;
    }
    ln = p1;
    lnm1 = p0;
  };
  double z = 0;
  for (int i = 0; i < n; ++i) {
    if (i == 0)
      z = 3.0 / (1 + 2.4 * n);
    else if (i == 1)
      z += 15.0 / (1 + 2.5 * n);
    else {
      const double a = i - 1;
      z += (1 + 2.55 * a) / (1.9 * a) * (z - r.x[i - 2]);
    }
    double ln = 0, lnm1 = 0, dl = 1;
    for (int it = 0; it < 200; ++it) {
      laguerre(z, ln, lnm1);
      dl = n * (ln - lnm1) / z;
      const double dz = ln / dl;
      z -= dz;
      if (std::abs(dz) <= 1e-15 * std::abs(z)) break;
    }
    laguerre(z, ln, lnm1);
    dl = n * (ln - lnm1) / z;
    r.x[i] = z;
    r.w[i] = 1.0 / (z * dl * dl);
  }
  nodes = std::move(r.x);
  weights = std::move(r.w);
}

namespace {

struct Rules {
  std::array<Rule, kMaxNodes + 1> legendre, laguerre;
  Rules() {
    for (int n = 1; n <= kMaxNodes; ++n) {
      const airlight::GaussLegendreRule& g = airlight::gauss_legendre(n);
      legendre[n].x = g.nodes;
      legendre[n].w = g.weights;
      gauss_laguerre_rule(n, laguerre[n].x, laguerre[n].w);
    }
  }
};

const Rules& rules() {
  static const Rules r;
  return r;
}

// Kronrod's 15-point extension of the 7-point Gauss rule on [-1, 1] (the constants of
// QUADPACK's qk15): abscissae x_k for k = 0..7 (x_7 = 0), the Gauss nodes are the odd k.
constexpr double kXk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                           0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                           0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                           0.207784955007898467600689403773245, 0.0};
constexpr double kWk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                           0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                           0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                           0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

// ---------------------------------------------------------------------------------------------
// The segment in v, and nodes in each panel variable.
// ---------------------------------------------------------------------------------------------

double v_of_u(double u) {
  if (std::isinf(u)) return u > 0 ? inf : 0.0;
  const double r = std::hypot(1.0, u);
  return u >= 0 ? u + r : 1.0 / (r - u);
}

// The kinds of panel and their variables, each an offset from the segment's start so that a
// short segment keeps its width's relative precision: φ - φ_a, ρ - ln v_a, s = H (v - v_a).
enum class Var { phi, rho, s_finite, s_laguerre };

struct Panel {
  Var var;
  double a = 0, b = 0;  // range of the offset (s_laguerre: b unused)
};

// A segment reduced to what the panels need. Every v past the start is kept as its distance
// from v_a (dv_*), formed without cancellation.
struct Segment {
  double H = 0;         // σt h
  double va = 0;        // v at the start
  double phi_a = 0;     // atan v_a
  double dv1 = 0;       // end of the near panel, minus v_a
  double dvend = 0;     // end of the integration (cut or segment end) minus v_a; ∞ when H = 0
  double dv = 0;        // v_b - v_a (∞ for an infinite segment)
  double log_pref = 0;  // ln(e^{-σt(t0 + d0)} / h)
  bool cut = false;     // the integration ends at the extinction cut (the segment runs beyond it)
};

// φ - φ_a at v = v_a + dv: atan(dv / (1 + v_a (v_a + dv))) (no difference of two arctangents).
double phi_offset(const Segment& sg, double dv) {
  if (std::isinf(dv)) return std::atan2(1.0, sg.va);  // π/2 - φ_a, without cancellation
  return std::atan2(dv, 1 + sg.va * (sg.va + dv));
}

// Node buffers: sin θ, cos θ, and the weight including the Jacobian and the extinction.
struct Nodes {
  std::vector<double> s, c, w;
  std::size_t size() const { return s.size(); }
  void clear() {
    s.clear();
    c.clear();
    w.clear();
  }
  void resize(std::size_t n) {
    s.resize(n);
    c.resize(n);
    w.resize(n);
  }
};

// The 15 Kronrod points as a rule on [-1, 1] (ascending).
const Rule& kronrod_rule() {
  static const Rule r = [] {
    Rule k;
    for (int i = 0; i < 15; ++i) {
      const int m = i < 8 ? i : 14 - i;
      k.x.push_back(i < 8 ? -kXk[m] : kXk[m]);
      k.w.push_back(kWk[m]);
    }
    return k;
  }();
  return r;
}

// Appends the rule (on [-1, 1], or Laguerre's on [0, ∞) for s_laguerre) mapped onto panel p,
// with weights for ∫ e^{-H(v - v_a)} (...) dθ (quadrature_nodes.hpp).
void add_panel(const Segment& sg, const Panel& p, const Rule& rule, Nodes& out) {
  detail::NodeParams np;
  np.kind = static_cast<int>(p.var);
  np.H = sg.H;
  np.va = sg.va;
  if (p.var == Var::s_laguerre) {
    np.mid = p.a;
    np.weight_scale = std::exp(-p.a);
  } else {
    np.mid = 0.5 * (p.a + p.b);
    np.half = 0.5 * (p.b - p.a);
  }
  const std::size_t at = out.size(), n = rule.x.size();
  out.resize(at + n);
  detail::panel_nodes(np, rule.x.data(), rule.w.data(), n, &out.s[at], &out.c[at], &out.w[at]);
}

class QuadratureMethod : public GradedQuadrature {
 public:
  QuadratureMethod(QuadratureKind kind, double tol, const GradedMultipliers* given)
      : m_kind(kind), m_tol(std::clamp(tol, 1e-14, 0.1)),
        m_mult(given ? *given : graded_multipliers(m_tol)), m_fixed_mult(given != nullptr) {
    rules();
  }

  std::string name() const override {
    char buf[64];
    if (m_fixed_mult)
      std::snprintf(buf, sizeof buf, "graded-m:%.4g/%.4g/%.4g", m_mult.near, m_mult.middle, m_mult.far);
    else
      std::snprintf(buf, sizeof buf, "%s:%.3g", m_kind == QuadratureKind::graded ? "graded" : "gk", m_tol);
    return buf;
  }

  void prepare(const RayLightGeometry& geometry, const CosinePolynomial& phase,
               const CosinePolynomial& distribution) override {
    m_g = geometry;
    m_plan.valid = false;
    m_phase = &phase;
    m_dist = &distribution;
    m_order = phase.order() + distribution.order();
    if (m_kind == QuadratureKind::adaptive_kronrod) {
      // max|Φ|·max|D| for the bound B of the stopping rule: recomputed only when the
      // polynomials change (max_abs costs ~0.15 ms at order 100; a renderer's light and medium,
      // a study's repetitions, keep theirs).
      if (phase.legendre() != m_phase_key) {
        m_phase_key = phase.legendre();
        m_phase_max = phase.max_abs();
      }
      if (distribution.legendre() != m_dist_key) {
        m_dist_key = distribution.legendre();
        m_dist_max = distribution.max_abs();
      }
    }
  }

  double evaluate(double sigma_t, double t0, double t1) override {
    if (!(t1 > t0) || m_phase == nullptr || !(sigma_t >= 0)) return 0;
    Segment sg;
    double r;
    if (m_plan.valid && m_plan.sigma_t == sigma_t && m_plan.t0 == t0 && m_plan.t1 == t1) {
      // planned_nodes() just planned this segment: its panels and counts are reused.
      m_plan.valid = false;
      if (!m_plan.live) return 0;
      sg = m_plan.sg;
      r = graded_panels(sg, m_plan.p, m_plan.n, m_plan.count);
    } else {
      if (!segment(sigma_t, t0, t1, sg)) return 0;
      r = m_kind == QuadratureKind::graded ? graded(sg) : adaptive(sg);
    }
    const double a = std::exp(sg.log_pref) * r;
    return std::isfinite(a) ? a : 0.0;
  }

  // (Graded only; kept for the next evaluate() of the same segment.)
  int planned_nodes(double sigma_t, double t0, double t1, airlight::SegmentEnds* ends) const override {
    if (ends) *ends = airlight::SegmentEnds{};
    Plan& pl = m_plan;
    pl = Plan{};
    pl.valid = m_kind == QuadratureKind::graded;
    pl.sigma_t = sigma_t;
    pl.t0 = t0;
    pl.t1 = t1;
    if (!(t1 > t0) || m_phase == nullptr || !(sigma_t >= 0) || !segment(sigma_t, t0, t1, pl.sg)) return 0;
    pl.live = true;
    if (ends) {
      ends->H = pl.sg.H;
      ends->v_a = pl.sg.va;
      ends->dv = pl.sg.dv;
    }
    pl.n = panels(pl.sg, m_kind == QuadratureKind::graded, pl.p);
    int total = 0;
    for (int k = 0; k < pl.n; ++k) {
      const int n = node_count(extent(pl.sg, pl.p[k]), pl.p[k].var);
      pl.count[k] = n;
      if (pl.p[k].var == Var::s_laguerre) {
        total += std::min(n, kMaxNodes);
        continue;
      }
      const int pieces = (n + kPieceNodes - 1) / kPieceNodes;
      total += pieces == 1 ? n : pieces * std::min(kMaxNodes, (n + pieces - 1) / pieces + 4);
    }
    return total;
  }

 private:
  bool segment(double sigma_t, double t0, double t1, Segment& sg) const {
    const double h = m_g.h;
    const double ua = airlight::ray_light_u(m_g, t0);
    const double ub = std::isinf(t1) ? inf : airlight::ray_light_u(m_g, t1);
    sg.H = sigma_t * h;
    sg.va = v_of_u(ua);
    sg.phi_a = std::atan(sg.va);
    if (!(sg.va > 0)) return false;
    // v_b - v_a = (u_b - u_a)(1 + (u_a + u_b)/(r_a + r_b)) = (u_b - u_a)(v_a + v_b)/(r_a + r_b),
    // r = √(1+u²) (since r + u = v), with u_b - u_a = (t1 - t0)/h: no cancellation however
    // short the segment or however far before the light it lies.
    double dvb = inf;
    if (!std::isinf(ub))
      dvb = (t1 - t0) / h * (sg.va + v_of_u(ub)) / (std::hypot(1.0, ua) + std::hypot(1.0, ub));
    if (!(dvb > 0)) return false;
    sg.log_pref = -sigma_t * (t0 + h * std::hypot(1.0, ua)) - std::log(h);
    // The cut: the tail beyond τ optical depths is at most e^{-τ} of the start's integrand per
    // unit angle, so τ = ln(1e3 / tol) + 1 leaves it below the tolerance's share of 1e-3 B.
    sg.dvend = dvb;
    sg.dv = dvb;
    sg.cut = false;
    if (sg.H > 0) {
      const double tau = std::min(36.0, std::log(1e3 / m_tol) + 1);
      if (tau / sg.H < dvb) {
        sg.dvend = tau / sg.H;
        sg.cut = true;
      }
    }
    const double near = sg.H > 0 ? 2 / sg.H : inf;
    sg.dv1 = std::min({sg.dvend, std::max(2.0 - sg.va, 0.0), near});
    return true;
  }

  // The initial panels: the near φ panel, a middle ρ panel, and the far panel in s where the
  // rest of the integrand is smooth on the optical-depth scale (s_laguerre only for the graded
  // rule, and only past the cut: Kronrod needs a finite range).
  int panels(const Segment& sg, bool allow_laguerre, Panel out[3]) const {
    int n = 0;
    if (sg.H == 0) {  // no extinction: the integrand is a trigonometric polynomial in θ
      out[n++] = {Var::phi, 0.0, phi_offset(sg, sg.dvend)};
      return n;
    }
    if (sg.dv1 > 0) out[n++] = {Var::phi, 0.0, phi_offset(sg, sg.dv1)};
    if (!(sg.dvend > sg.dv1)) return n;
    auto rho = [&](double dv) { return std::log1p(dv / sg.va); };
    // Smooth on the optical-depth scale from v_2 on: 2/(1+v²) changes by 2v/(1+v²)/H ≤ 2/(vH)
    // of itself per optical depth, and a harmonic of degree N of θ turns by N·2/((1+v²) H)
    // per optical depth; both ≤ 1/4 beyond v_2 = max(8/H, √(8N/H)).
    const double dv2 = std::max(sg.dv1, std::max(8 / sg.H, std::sqrt(8.0 * m_order / sg.H)) - sg.va);
    if (dv2 < sg.dvend) {
      if (dv2 > sg.dv1) out[n++] = {Var::rho, rho(sg.dv1), rho(dv2)};
      const double s2 = sg.H * dv2;
      if (sg.cut && allow_laguerre)
        out[n++] = {Var::s_laguerre, s2, inf};
      else
        out[n++] = {Var::s_finite, s2, sg.H * sg.dvend};
    } else {
      out[n++] = {Var::rho, rho(sg.dv1), rho(sg.dvend)};
    }
    return n;
  }

  // Angle, optical depth and ln-v length of a panel (for the node-count model).
  struct Extent {
    double dtheta, tau, lnv;
  };
  Extent extent(const Segment& sg, const Panel& p) const {
    // θ between v_a + dv_a and v_a + dv_b: twice the φ difference.
    auto dtheta = [&](double dva, double dvb) { return 2 * (phi_offset(sg, dvb) - phi_offset(sg, dva)); };
    switch (p.var) {
      case Var::phi: {
        const double dv = std::sin(p.b) / (std::cos(sg.phi_a + p.b) * std::cos(sg.phi_a));
        return {2 * (p.b - p.a), std::isfinite(dv) ? sg.H * dv : 0.0, 0.0};
      }
      case Var::rho: {
        const double dva = sg.va * std::expm1(p.a), dvb = sg.va * std::expm1(p.b);
        return {dtheta(dva, dvb), sg.H * (dvb - dva), p.b - p.a};
      }
      case Var::s_finite:
        // Gauss–Legendre must resolve e^{-s} over the panel's optical depth as well.
        return {dtheta(p.a / sg.H, p.b / sg.H), p.b - p.a, 0.0};
      case Var::s_laguerre:
        // The angle swept over the first 10 optical depths (the weight e^{-s} is in the rule).
        return {dtheta(p.a / sg.H, (p.a + 10) / sg.H), 0.0, 0.0};
    }
    return {0, 0, 0};
  }

  int node_count(const Extent& e, Var var) const {
    // Laguerre's error for a rest analytic within distance D of [0, ∞) falls like
    // e^{-2√(nD)}: more nodes per digit than Legendre on a panel of comparable size.
    const double base = var == Var::s_laguerre ? 2.5 : var == Var::phi ? 2.0 : 1.0;
    const double model = base + 0.35 * m_order * e.dtheta + 0.25 * e.tau + e.lnv;
    const double m = var == Var::phi ? m_mult.near : var == Var::rho ? m_mult.middle : m_mult.far;
    return std::clamp(static_cast<int>(std::ceil(m * model)), 1, kMaxModelNodes);
  }

  // Σ w_i Φ(-s_i) D(d_el s_i + d_c c_i) over the buffered nodes (each term also kept in
  // m_f_at); also Σ |w_i Φ D|. Φ and D by Clenshaw across the nodes (airlight/simd.hpp).
  double sum_nodes(double* abs_sum = nullptr) {
    const std::size_t n = m_nodes.size();
    m_x.resize(n);
    m_phi.resize(n);
    m_d.resize(n);
    m_f_at.resize(n);
    for (std::size_t i = 0; i < n; ++i) m_x[i] = -m_nodes.s[i];
    airlight::legendre_series_batch(m_phase->legendre().data(), m_phase->order(), m_x.data(), m_phi.data(), n);
    for (std::size_t i = 0; i < n; ++i)
      m_x[i] = std::clamp(m_g.d_el * m_nodes.s[i] + m_g.d_c * m_nodes.c[i], -1.0, 1.0);
    airlight::legendre_series_batch(m_dist->legendre().data(), m_dist->order(), m_x.data(), m_d.data(), n);
    double sum = 0, abs_total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double f = m_nodes.w[i] * m_phi[i] * m_d[i];
      m_f_at[i] = f;
      sum += f;
      abs_total += std::abs(f);
    }
    if (abs_sum) *abs_sum = abs_total;
    return sum;
  }

  double graded(const Segment& sg) {
    Panel p[3];
    int count[3];
    const int np = panels(sg, true, p);
    for (int k = 0; k < np; ++k) count[k] = node_count(extent(sg, p[k]), p[k].var);
    return graded_panels(sg, p, np, count);
  }

  // The graded rule on panels p[0..np) with count[k] nodes each (node_count's model).
  double graded_panels(const Segment& sg, const Panel* p, int np, const int* count) {
    m_nodes.clear();
    const Rules& r = rules();
    for (int k = 0; k < np; ++k) {
      const int n = count[k];
      if (p[k].var == Var::s_laguerre) {
        add_panel(sg, p[k], r.laguerre[std::min(n, kMaxNodes)], m_nodes);
        continue;
      }
      // A finite panel that needs more than kPieceNodes nodes (high orders over a wide angle)
      // is split into equal pieces, each with its share plus 4 for the digits.
      const int pieces = (n + kPieceNodes - 1) / kPieceNodes;
      const int each = pieces == 1 ? n : std::min(kMaxNodes, (n + pieces - 1) / pieces + 4);
      const double width = (p[k].b - p[k].a) / pieces;
      for (int j = 0; j < pieces; ++j) {
        const double a = p[k].a + j * width, b = j + 1 == pieces ? p[k].b : a + width;
        add_panel(sg, {p[k].var, a, b}, r.legendre[each], m_nodes);
      }
    }
    return sum_nodes();
  }

  // One Kronrod panel: the 15-point value, the 7-point Gauss value from the same samples, and
  // QUADPACK's error estimate resasc · min(1, (200 |K - G| / resasc)^{3/2}).
  struct KPanel {
    Panel p;
    double value = 0, error = 0, weight = 0;  // weight: Σ w_i, the panel's isotropic integral
  };
  KPanel kronrod(const Segment& sg, const Panel& p) {
    m_nodes.clear();
    add_panel(sg, p, kronrod_rule(), m_nodes);
    double abs_sum = 0;
    const double k15 = sum_nodes(&abs_sum);
    // The node order of add_panel is -x_0..-x_6, x_7 = 0, x_6..x_0: Gauss nodes are those with
    // odd k; f/w_k recovers the integrand times the Jacobian at each node.
    double g7 = 0, mean = 0;
    double fx[15];
    for (int i = 0; i < 15; ++i) {
      const int k = i < 8 ? i : 14 - i;
      fx[i] = m_f_at[i] / kWk[k];
      mean += m_f_at[i];
      if (k % 2 == 1) g7 += kWg[k / 2] * fx[i];
    }
    mean *= 0.5;
    double resasc = 0;
    for (int i = 0; i < 15; ++i) {
      const int k = i < 8 ? i : 14 - i;
      resasc += kWk[k] * std::abs(fx[i] - mean);
    }
    // mean is the panel's average of f (the weights sum to 2); resasc measures the spread of f
    // about it, in the same units as k15.
    const double diff = std::abs(k15 - g7);
    double err = diff;
    if (resasc > 0 && diff > 0) err = resasc * std::min(1.0, std::pow(200 * diff / resasc, 1.5));
    // QUADPACK's floor for rounding: 50 ulps of Σ|w f|.
    err = std::max(err, 50 * std::numeric_limits<double>::epsilon() * abs_sum);
    double weight = 0;
    for (std::size_t i = 0; i < m_nodes.size(); ++i) weight += m_nodes.w[i];
    return {p, k15, err, weight};
  }

  double adaptive(const Segment& sg) {
    Panel p[3];
    const int np = panels(sg, false, p);
    m_work.clear();
    for (int k = 0; k < np; ++k) m_work.push_back(kronrod(sg, p[k]));
    constexpr int kMaxPanels = 500;
    const double max_product = m_phase_max * m_dist_max;
    for (;;) {
      double value = 0, error = 0, isotropic = 0;
      std::size_t worst = 0;
      for (std::size_t i = 0; i < m_work.size(); ++i) {
        value += m_work[i].value;
        error += m_work[i].error;
        isotropic += m_work[i].weight;
        if (m_work[i].error > m_work[worst].error) worst = i;
      }
      // The mixed error's own scale: |A| + 1e-3 B, B = (isotropic integral) max|Φ| max|D|.
      if (error <= m_tol * (std::abs(value) + 1e-3 * isotropic * max_product) || m_work.size() >= kMaxPanels ||
          !std::isfinite(error))
        return value;
      const Panel q = m_work[worst].p;
      const double mid = 0.5 * (q.a + q.b);
      if (!(mid > q.a && mid < q.b)) return value;  // the panel cannot be split further
      m_work[worst] = kronrod(sg, {q.var, q.a, mid});
      m_work.push_back(kronrod(sg, {q.var, mid, q.b}));
    }
  }

  QuadratureKind m_kind;
  double m_tol;
  GradedMultipliers m_mult;
  bool m_fixed_mult;  // graded-m:M (the multiplier as given; the cut then assumes tol 1e-12)
  // The last planned_nodes() segment and its plan.
  struct Plan {
    bool valid = false, live = false;
    double sigma_t = 0, t0 = 0, t1 = 0;
    Segment sg;
    Panel p[3];
    int n = 0, count[3] = {0, 0, 0};
  };
  mutable Plan m_plan;
  RayLightGeometry m_g;
  const CosinePolynomial* m_phase = nullptr;
  const CosinePolynomial* m_dist = nullptr;
  int m_order = 0;
  Nodes m_nodes;
  std::vector<double> m_x, m_phi, m_d, m_b1, m_b2, m_f_at;
  std::vector<KPanel> m_work;
  std::vector<double> m_phase_key, m_dist_key;  // the polynomials m_phase_max, m_dist_max belong to
  double m_phase_max = 0, m_dist_max = 0;
};

}  // namespace

GradedMultipliers graded_multipliers(double tol) {
  // Calibrated points (log10 tol; near, middle, far multipliers): per panel kind, the smallest
  // multiplier beyond which that kind's panels meet a quarter of the tolerance on all 8000
  // calibration segments of `tools/calibrate_graded.py --count 8000` (seed 1) while the other
  // kinds are integrated to ~1e-14. The calibration's reference, the closed form, is good to
  // ~1e-12 there (the floor every multiplier reaches is 9.3e-13), so the 1e-12 point cannot be
  // calibrated against it: it is extrapolated linearly in log10 tol from the last two points.
  // The mpmath tables stay held out for the tests (tests/airlight/test_segments.cpp).
  struct Point {
    double log_tol;
    GradedMultipliers m;
  };
  static constexpr Point kPoints[] = {
      {-12, {4.5, 3.4, 5.6}}, {-9, {3.5, 2.8, 4.1}}, {-6, {2.5, 2.2, 2.6}}, {-3, {1.0, 1.4, 1.6}}};
  const double l = std::clamp(std::log10(tol), -12.0, -3.0);
  for (int i = 0; i < 3; ++i)
    if (l <= kPoints[i + 1].log_tol) {
      const double f = (l - kPoints[i].log_tol) / (kPoints[i + 1].log_tol - kPoints[i].log_tol);
      const GradedMultipliers& a = kPoints[i].m;
      const GradedMultipliers& b = kPoints[i + 1].m;
      return {a.near + f * (b.near - a.near), a.middle + f * (b.middle - a.middle), a.far + f * (b.far - a.far)};
    }
  return kPoints[3].m;
}

std::unique_ptr<airlight::SegmentMethod> make_quadrature_method(QuadratureKind kind, double tol) {
  return std::make_unique<QuadratureMethod>(kind, tol, nullptr);
}

std::unique_ptr<GradedQuadrature> make_graded_quadrature(double tol) {
  return std::make_unique<QuadratureMethod>(QuadratureKind::graded, tol, nullptr);
}

std::unique_ptr<airlight::SegmentMethod> make_graded_method_with_multipliers(const GradedMultipliers& m) {
  return std::make_unique<QuadratureMethod>(QuadratureKind::graded, 1e-12, &m);
}

}  // namespace haze::methods
