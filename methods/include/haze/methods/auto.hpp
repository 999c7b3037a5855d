#pragma once
// `auto:TOL`: per segment, the cheaper of the closed form (closed-form:TOL) and the graded
// quadrature (graded:TOL), chosen by a cost model before either is evaluated (never by trial
// evaluation). Both meet TOL on every row of the test tables (tests/airlight/test_segments.cpp),
// so the choice is one of speed only.
//
// The model predicts ns per segment from what is known before evaluating:
//   graded       g0 + n·(g1 + g2·(N_Φ + N_D + 2)),  n = the graded rule's a-priori node count
//                (GradedQuadrature::planned_nodes: the same model that sizes its panels);
//   closed form  [p0 + p1·(N_D + 1)² + p2·(N_Φ + 1)(N_D + 1)]  if this (ray, light) is not
//                prepared yet (Legendre → Fourier of D, the convolution with the cached phase),
//                plus the route's cost (airlight::plan_route, moments.hpp):
//                  H = 0:          z0 + z1·(N + 1)
//                  short interval: pieces·(s0 + s1·(N + 1))   (the far tail: several pieces)
//                  forward:        f0 + f1·(N + 1)
//                  Olver:          o0 + o1·K,  K the estimated elimination length.
// The constants are least-squares fits to timings of random segments that are not the test
// tables (`haze bench auto`, which prints them and how well the choice does; docs/study).
// The closed form is prepared lazily, at the first segment it is chosen for, and then costs
// only its route for the (ray, light)'s other segments (a render's colour channels and lit
// intervals).
#include <memory>
#include <string>

#include "haze/airlight/closed_form.hpp"
#include "haze/airlight/method.hpp"
#include "haze/methods/quadrature.hpp"

namespace haze::methods {

struct AutoCostModel {
  double p0, p1, p2;      // closed form's prepare
  double z0, z1;          // H = 0
  double s0, s1;          // per short piece
  double f0, f1;          // forward recurrence
  double o0, o1;          // Olver's elimination
  double g0, g1, g2;      // graded quadrature
};
// The constants measured by `haze bench auto` (see auto.cpp for the run).
AutoCostModel measured_auto_cost_model();

class AutoMethod final : public airlight::SegmentMethod {
 public:
  explicit AutoMethod(double tol, const AutoCostModel& model = measured_auto_cost_model());
  std::string name() const override;
  void prepare(const airlight::RayLightGeometry& geometry, const airlight::CosinePolynomial& phase,
               const airlight::CosinePolynomial& distribution) override;
  double evaluate(double sigma_t, double t0, double t1) override;

  // The model's predictions (ns) for a segment of the last prepare()'s ray and light, the
  // closed form's with its prepare counted as evaluate() would count it now.
  struct Prediction {
    double closed_form = 0, graded = 0;
    int graded_nodes = 0;
    airlight::RoutePlan route;
  };
  Prediction predict(double sigma_t, double t0, double t1) const;
  // Whether the last evaluate() used the closed form (for studies and tests).
  bool last_was_closed_form() const { return m_last_closed_form; }

 private:
  double prepare_cost() const;  // 0 once the closed form is prepared for this (ray, light)
  double route_cost(const airlight::RoutePlan& route) const;
  double graded_cost(int nodes) const;
  double m_tol;
  AutoCostModel m_model;
  airlight::ClosedFormMethod m_closed_form;
  std::unique_ptr<GradedQuadrature> m_graded;
  airlight::RayLightGeometry m_geometry;
  const airlight::CosinePolynomial* m_phase = nullptr;
  const airlight::CosinePolynomial* m_distribution = nullptr;
  bool m_closed_form_ready = false;
  bool m_last_closed_form = false;
};

}  // namespace haze::methods
