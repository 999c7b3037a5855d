// The batched kernels' vector arithmetic: complex numbers as two vectors, their products,
// norms and reciprocals written out operation for operation as the scalar path writes them
// (expint_detail.hpp: cmul, norm2, recip_plain, mul_add_rounded, lane_atan2_first_quadrant),
// and the vector types of the kernels.
//
// Per-target code for Highway's foreach_target: included (with expint_batch-inl.h and
// moments_batch-inl.h) by batch.cpp, the one file compiled once per target, after
// hwy/highway.h. The include guard toggles with HWY_TARGET_TOGGLE, as in Highway's own -inl.h
// headers, so each target's pass sees this code once.
#include <cstddef>
#include <numbers>

#if defined(HAZE_AIRLIGHT_BATCH_COMPLEX_INL_H_) == defined(HWY_TARGET_TOGGLE)
#ifdef HAZE_AIRLIGHT_BATCH_COMPLEX_INL_H_
#undef HAZE_AIRLIGHT_BATCH_COMPLEX_INL_H_
#else
#define HAZE_AIRLIGHT_BATCH_COMPLEX_INL_H_
#endif

#include <hwy/highway.h>
#include <hwy/contrib/math/math-inl.h>

HWY_BEFORE_NAMESPACE();
namespace haze::airlight::HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using D = hn::ScalableTag<double>;
using V = hn::Vec<D>;
using M = hn::Mask<D>;
using DI = hn::RebindToSigned<D>;

constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(double);

// Complex numbers as two vectors of real and imaginary parts.
struct C {
  V re, im;
};

// a·b + c rounded twice, as the scalar path's detail::mul_add_rounded (the library is
// compiled with -ffp-contract=off, so neither side is fused behind our back).
HWY_INLINE V MulAddRounded(V a, V b, V c) { return hn::Add(hn::Mul(a, b), c); }

HWY_INLINE C CAdd(C a, C b) { return {hn::Add(a.re, b.re), hn::Add(a.im, b.im)}; }
HWY_INLINE C CSub(C a, C b) { return {hn::Sub(a.re, b.re), hn::Sub(a.im, b.im)}; }
// Products and sums without fused multiply-adds, rounded as std::complex rounds them in the
// scalar path: the forward recurrence multiplies rounding differences by its growth, so the
// two paths agree best when their arithmetic is the same operation for operation.
HWY_INLINE C CMul(C a, C b) {
  return {hn::Sub(hn::Mul(a.re, b.re), hn::Mul(a.im, b.im)), hn::Add(hn::Mul(a.re, b.im), hn::Mul(a.im, b.re))};
}
HWY_INLINE C CScale(C a, V s) { return {hn::Mul(a.re, s), hn::Mul(a.im, s)}; }
HWY_INLINE V CNorm(C a) { return hn::Add(hn::Mul(a.re, a.re), hn::Mul(a.im, a.im)); }
// 1/w by Smith's algorithm, as expint.cpp's reciprocal (both branches, selected per lane).
HWY_INLINE C CRecipSmith(D d, C w) {
  const V one = hn::Set(d, 1.0);
  const M re_big = hn::Ge(hn::Abs(w.re), hn::Abs(w.im));
  const V big = hn::IfThenElse(re_big, w.re, w.im), small = hn::IfThenElse(re_big, w.im, w.re);
  const V r = hn::Div(small, big);
  const V dd = hn::Div(one, hn::Add(big, hn::Mul(small, r)));
  const V rd = hn::Mul(r, dd);
  return {hn::IfThenElse(re_big, dd, rd), hn::Neg(hn::IfThenElse(re_big, rd, dd))};
}
// 1/w = conj(w)/|w|² for 1e-150 < |w| < 1e150.
HWY_INLINE C CRecip(D d, C w) {
  const V s = hn::Div(hn::Set(d, 1.0), CNorm(w));
  return {hn::Mul(w.re, s), hn::Neg(hn::Mul(w.im, s))};
}
HWY_INLINE C CSelect(M m, C a, C b) { return {hn::IfThenElse(m, a.re, b.re), hn::IfThenElse(m, a.im, b.im)}; }
HWY_INLINE C CSet(D d, double re, double im) { return {hn::Set(d, re), hn::Set(d, im)}; }

// atan2(y, x) for x, y ≥ 0 (not both 0): atan of the smaller over the larger.
HWY_INLINE V Atan2FirstQuadrant(D d, V y, V x) {
  const V big = hn::Max(x, y), small = hn::Min(x, y);
  const V a = hn::Atan(d, hn::Div(small, big));
  return hn::IfThenElse(hn::Gt(y, x), hn::Sub(hn::Set(d, 0.5 * std::numbers::pi), a), a);
}

}  // namespace haze::airlight::HWY_NAMESPACE
HWY_AFTER_NAMESPACE();

#endif  // HAZE_AIRLIGHT_BATCH_COMPLEX_INL_H_
