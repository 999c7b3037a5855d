// auto:TOL (auto.hpp).
#include "haze/methods/auto.hpp"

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

AutoMethod::Prediction AutoMethod::predict(double sigma_t, double t0, double t1) const {
  Prediction p;
  if (m_phase == nullptr || !(t1 > t0)) return p;
  const AutoCostModel& c = m_model;
  const double np = m_phase->order() + 1.0, nd = m_distribution->order() + 1.0;
  const double n1 = np + nd - 1;  // N + 1
  p.graded_nodes = m_graded->planned_nodes(sigma_t, t0, t1);
  p.graded = c.g0 + p.graded_nodes * (c.g1 + c.g2 * (np + nd));
  const airlight::SegmentEnds ends = airlight::segment_ends(m_geometry, sigma_t, t0, t1);
  p.route = airlight::plan_route(ends, static_cast<std::size_t>(n1 - 1));
  double route = 0;
  switch (p.route.route) {
    case airlight::MomentRoute::zero_extinction: route = c.z0 + c.z1 * n1; break;
    case airlight::MomentRoute::short_interval: route = p.route.pieces * (c.s0 + c.s1 * n1); break;
    case airlight::MomentRoute::forward: route = c.f0 + c.f1 * n1; break;
    case airlight::MomentRoute::olver: route = c.o0 + c.o1 * p.route.olver_steps; break;
  }
  p.closed_form = route + (m_closed_form_ready ? 0.0 : c.p0 + c.p1 * nd * nd + c.p2 * np * nd);
  return p;
}

double AutoMethod::evaluate(double sigma_t, double t0, double t1) {
  m_last_closed_form = false;
  if (m_phase == nullptr || !(t1 > t0)) return 0;
  const Prediction p = predict(sigma_t, t0, t1);
  if (p.closed_form < p.graded) {
    if (!m_closed_form_ready) {
      m_closed_form.prepare(m_geometry, *m_phase, *m_distribution);
      m_closed_form_ready = true;
    }
    m_last_closed_form = true;
    return m_closed_form.evaluate(sigma_t, t0, t1);
  }
  return m_graded->evaluate(sigma_t, t0, t1);
}

}  // namespace haze::methods
