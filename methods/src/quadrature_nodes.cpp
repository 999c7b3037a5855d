// Node transforms of the graded and Gauss–Kronrod quadratures (quadrature_nodes.hpp). Highway
// compiles this file once per target instruction set and dispatches at the first call.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "quadrature_nodes.cpp"
#include <hwy/foreach_target.h>  // must come before highway.h
#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

#include "quadrature_nodes.hpp"

HWY_BEFORE_NAMESPACE();
namespace haze::methods::detail::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Per panel kind, v and the weight at a vector of nodes (variables as in quadrature.cpp):
//  φ:  δ = φ - φ_a, t = tan δ: v = (v_a + t)/(1 - v_a t), v - v_a = t (1 + v_a²)/(1 - v_a t)
//      (tan's addition formula: one sine and cosine per node, no difference of tangents);
//      weight 2·half·w·e^{-H (v - v_a)}.
//  ρ:  r = ρ - ln v_a, v = v_a e^r, v - v_a = v_a expm1(r); weight half·w·e^{-H(v - v_a)}·cos θ.
//  s:  v = v_a + s/H; weight half·w·e^{-s}·2/(H (1 + v²)) (Laguerre: w·e^{-start}·2/(H(1+v²))).
// Then, with q = min(v, 1/v): sin θ = ±(1 - q²)/(1 + q²) (+ for v ≥ 1), cos θ = 2q/(1 + q²).
template <class D, class V>
HWY_INLINE void Node(D d, const NodeParams& p, V x, V w, V& s_out, V& c_out, V& w_out) {
  const V one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V va = hn::Set(d, p.va), H = hn::Set(d, p.H);
  V v, weight;
  if (p.kind == kPhi) {
    const V delta = hn::MulAdd(hn::Set(d, p.half), x, hn::Set(d, p.mid));
    const V t = hn::Div(hn::Sin(d, delta), hn::Cos(d, delta));
    const V den = hn::NegMulAdd(va, t, one);  // 1 - v_a t > 0 inside the near panel
    v = hn::Div(hn::Add(va, t), den);
    const V dv = hn::Div(hn::Mul(t, hn::MulAdd(va, va, one)), den);
    const V e = hn::Exp(d, hn::Neg(hn::Mul(H, dv)));
    weight = hn::Mul(hn::Set(d, 2 * p.half), hn::Mul(w, e));
  } else if (p.kind == kRho) {
    const V r = hn::MulAdd(hn::Set(d, p.half), x, hn::Set(d, p.mid));
    const V em = hn::Expm1(d, r);
    v = hn::MulAdd(va, em, va);
    const V e = hn::Exp(d, hn::Neg(hn::Mul(H, hn::Mul(va, em))));
    weight = hn::Mul(hn::Set(d, p.half), hn::Mul(w, e));  // × cos θ below
  } else {
    const V s = p.kind == kSFinite ? hn::MulAdd(hn::Set(d, p.half), x, hn::Set(d, p.mid)) : hn::Add(hn::Set(d, p.mid), x);
    v = hn::Add(va, hn::Div(s, H));
    const V scale = p.kind == kSFinite ? hn::Mul(hn::Set(d, p.half), hn::Exp(d, hn::Neg(s))) : hn::Set(d, p.weight_scale);
    weight = hn::Div(hn::Mul(two, hn::Mul(w, scale)), hn::Mul(H, hn::MulAdd(v, v, one)));
  }
  const auto large = hn::Ge(v, one);
  const V q = hn::IfThenElse(large, hn::Div(one, v), v);
  const V q2 = hn::Mul(q, q);
  const V inv = hn::Div(one, hn::Add(one, q2));
  const V s_abs = hn::Mul(hn::Sub(one, q2), inv);
  s_out = hn::IfThenElse(large, s_abs, hn::Neg(s_abs));
  c_out = hn::Mul(hn::Mul(two, q), inv);
  w_out = p.kind == kRho ? hn::Mul(weight, c_out) : weight;
}

void PanelNodes(const NodeParams& p, const double* HWY_RESTRICT x, const double* HWY_RESTRICT w, size_t n,
                double* HWY_RESTRICT s, double* HWY_RESTRICT c, double* HWY_RESTRICT wo) {
  const hn::ScalableTag<double> d;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  for (; i + lanes <= n; i += lanes) {
    hn::Vec<decltype(d)> sv, cv, wv;
    Node(d, p, hn::LoadU(d, x + i), hn::LoadU(d, w + i), sv, cv, wv);
    hn::StoreU(sv, d, s + i);
    hn::StoreU(cv, d, c + i);
    hn::StoreU(wv, d, wo + i);
  }
  if (i < n) {  // the tail through a padded vector
    HWY_ALIGN double xb[hn::MaxLanes(d)] = {}, wb[hn::MaxLanes(d)] = {};
    HWY_ALIGN double sb[hn::MaxLanes(d)], cb[hn::MaxLanes(d)], ob[hn::MaxLanes(d)];
    for (size_t k = 0; i + k < n; ++k) {
      xb[k] = x[i + k];
      wb[k] = w[i + k];
    }
    hn::Vec<decltype(d)> sv, cv, wv;
    Node(d, p, hn::Load(d, xb), hn::Load(d, wb), sv, cv, wv);
    hn::Store(sv, d, sb);
    hn::Store(cv, d, cb);
    hn::Store(wv, d, ob);
    for (size_t k = 0; i + k < n; ++k) {
      s[i + k] = sb[k];
      c[i + k] = cb[k];
      wo[i + k] = ob[k];
    }
  }
}

}  // namespace haze::methods::detail::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace haze::methods::detail {

HWY_EXPORT(PanelNodes);

void panel_nodes(const NodeParams& p, const double* x, const double* w, std::size_t n, double* sin_theta,
                 double* cos_theta, double* weight) {
  HWY_DYNAMIC_DISPATCH(PanelNodes)(p, x, w, n, sin_theta, cos_theta, weight);
}

}  // namespace haze::methods::detail
#endif
