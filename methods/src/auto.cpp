// auto:TOL (auto.hpp).
#include "haze/methods/auto.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "haze/airlight/moments.hpp"

namespace haze::methods {

AutoCostModel measured_auto_cost_model() {
  // `nice -n -10 haze bench auto --count 3000 --seed 1` (2026-12-21, the 2-core development
  // machine, AVX-512 target): weighted least-squares fits of each term over its rows; checked
  // on other seeds by the same command (docs/study/README.md). The closed form's constants do
  // not depend on the tolerance (its shortcuts rarely change its work); the graded rule's
  // tolerance enters through its node count.
  return {74.48, 0.2378, 0.6545,  // prepare
          81.29, 10.05,           // H = 0
          193.7, 23.22,           // per short piece
          171.8, 11.13,           // forward
          580.7, 8.628,           // Olver
          283.9, 2.859, 0.2621};  // graded
}

AutoMethod::AutoMethod(double tol, const AutoCostModel& model)
    : m_tol(tol), m_model(model), m_closed_form(tol), m_graded(make_graded_quadrature(tol)) {}

std::string AutoMethod::name() const {
  char buf[48];
  std::snprintf(buf, sizeof buf, "auto:%.3g", m_tol);
  return buf;
}

void AutoMethod::prepare(const airlight::RayLightGeometry& geometry, const airlight::CosinePolynomial& phase,
                         const airlight::CosinePolynomial& distribution) {
  m_geometry = geometry;
  m_phase = &phase;
  m_distribution = &distribution;
  m_closed_form_ready = false;
  m_graded->prepare(geometry, phase, distribution);  // keeps the inputs only
}

double AutoMethod::prepare_cost() const {
  const double np = m_phase->order() + 1.0, nd = m_distribution->order() + 1.0;
  return m_closed_form_ready ? 0.0 : m_model.p0 + m_model.p1 * nd * nd + m_model.p2 * np * nd;
}

double AutoMethod::route_cost(const airlight::RoutePlan& route) const {
  const AutoCostModel& c = m_model;
  const double n1 = m_phase->order() + m_distribution->order() + 1.0;
  switch (route.route) {
    case airlight::MomentRoute::zero_extinction: return c.z0 + c.z1 * n1;
    case airlight::MomentRoute::short_interval: return route.pieces * (c.s0 + c.s1 * n1);
    case airlight::MomentRoute::forward: return c.f0 + c.f1 * n1;
    case airlight::MomentRoute::olver: return c.o0 + c.o1 * route.olver_steps;
  }
  return 0;
}

double AutoMethod::graded_cost(int nodes) const {
  const double np = m_phase->order() + 1.0, nd = m_distribution->order() + 1.0;
  return m_model.g0 + nodes * (m_model.g1 + m_model.g2 * (np + nd));
}

AutoMethod::Prediction AutoMethod::predict(double sigma_t, double t0, double t1) const {
  Prediction p;
  if (m_phase == nullptr || !(t1 > t0)) return p;
  p.graded_nodes = m_graded->planned_nodes(sigma_t, t0, t1);
  p.graded = graded_cost(p.graded_nodes);
  const airlight::SegmentEnds ends = airlight::segment_ends(m_geometry, sigma_t, t0, t1);
  p.route = airlight::plan_route(ends, static_cast<std::size_t>(m_phase->order() + m_distribution->order()));
  p.closed_form = prepare_cost() + route_cost(p.route);
  return p;
}

double AutoMethod::evaluate(double sigma_t, double t0, double t1) {
  m_last_closed_form = false;
  if (m_phase == nullptr || !(t1 > t0)) return 0;
  // The graded rule's plan (kept for its evaluate), which also gives H, v_a and Δv; from them
  // the closed form's route, its O(N) growth test only where forward and Olver would decide
  // differently. The closed form forms its own exact ends when it is chosen.
  airlight::SegmentEnds ends;
  const double graded = graded_cost(m_graded->planned_nodes(sigma_t, t0, t1, &ends));
  if (ends.v_a > 0) {
    const AutoCostModel& c = m_model;
    const std::size_t n = static_cast<std::size_t>(m_phase->order() + m_distribution->order());
    const double n1 = static_cast<double>(n) + 1;
    const double prepare = prepare_cost();
    const double cheapest_route = std::min({c.z0 + c.z1 * n1, c.s0 + c.s1 * n1, c.f0 + c.f1 * n1, c.o0});
    bool closed_form = false;
    if (prepare + cheapest_route < graded) {
      ends.v_b = ends.v_a + ends.dv;
      // Δθ = 2 atan(Δv/(1 + v_a v_b)) ≤ 2Δv/(1 + v_a v_b) (no arctangent: an upper bound only
      // makes the short-interval test stricter, and that route is then costed as another).
      ends.dtheta = std::isinf(ends.dv) ? 3.15 : std::min(3.15, 2 * ends.dv / (1 + ends.v_a * ends.v_b));
      airlight::RoutePlan r;
      const double beta = 0.5 * (static_cast<double>(n) * ends.dtheta + ends.H * ends.dv);
      if (ends.H == 0 || n == 0 || (std::isfinite(ends.dv) && beta <= 2)) {
        closed_form = prepare + route_cost(airlight::plan_route(ends, n)) < graded;  // O(1) there
      } else {
        r.route = airlight::MomentRoute::forward;
        const bool forward_wins = prepare + route_cost(r) < graded;
        const double root = std::sqrt(static_cast<double>(n)) + 10 / std::sqrt(ends.H);
        r.route = airlight::MomentRoute::olver;
        r.olver_steps = root * root;
        const bool olver_wins = prepare + route_cost(r) < graded;
        closed_form = forward_wins == olver_wins && !(ends.H < 1 && ends.H * ends.v_a > 100)
                          ? forward_wins
                          : prepare + route_cost(airlight::plan_route(ends, n)) < graded;
      }
    }
    if (closed_form) {
      if (!m_closed_form_ready) {
        m_closed_form.prepare(m_geometry, *m_phase, *m_distribution);
        m_closed_form_ready = true;
      }
      m_last_closed_form = true;
      return m_closed_form.evaluate(sigma_t, t0, t1);
    }
  }
  return m_graded->evaluate(sigma_t, t0, t1);
}

}  // namespace haze::methods
