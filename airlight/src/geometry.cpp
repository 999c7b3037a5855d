// Ray/light geometry of the air-light integral (paper Table 1, eq. 3-5).
//
// Rays that pass very close to a light are common (a lamp in view) and are where the integral
// is largest, so h must carry the full relative precision of the inputs: formed in double
// precision from w = eye - light, h has an absolute error ~1e-16·|w|, i.e. a relative error
// 1e-16·|w|/h (1e-10 for a ray passing 1e-6 of the distance from the light). The foot of the
// perpendicular is therefore computed in double-double arithmetic (error-free sums and fused
// products), including the normalisation of dir, and x_h is kept as an unevaluated sum.
#include "haze/airlight/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace haze::airlight {
namespace {

// Double-double: value = hi + lo, |lo| ≤ ulp(hi)/2.
struct DD {
  double hi = 0, lo = 0;
};

inline DD two_sum(double a, double b) {
  const double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
inline DD quick_two_sum(double a, double b) {
  const double s = a + b;
  return {s, b - (s - a)};
}
inline DD add(DD a, DD b) {
  DD s = two_sum(a.hi, b.hi);
  s.lo += a.lo + b.lo;
  return quick_two_sum(s.hi, s.lo);
}
inline DD mul(DD a, DD b) {
  const double p = a.hi * b.hi;
  const double e = std::fma(a.hi, b.hi, -p) + (a.hi * b.lo + a.lo * b.hi);
  return quick_two_sum(p, e);
}
inline DD neg(DD a) { return {-a.hi, -a.lo}; }
// sqrt by one Newton step from the double root.
inline DD sqrt_dd(DD a) {
  if (a.hi <= 0) return {0, 0};
  const double r = std::sqrt(a.hi);
  const DD rr = mul({r, 0}, {r, 0});
  const DD diff = add(a, neg(rr));
  return quick_two_sum(r, diff.hi / (2 * r));
}
// 1/a by one Newton step.
inline DD recip(DD a) {
  const double r = 1 / a.hi;
  const DD e = add({1, 0}, neg(mul(a, {r, 0})));  // 1 - a r
  return quick_two_sum(r, r * e.hi);
}

struct Vec3DD {
  DD x, y, z;
};
inline DD dot(const Vec3DD& a, const Vec3DD& b) { return add(add(mul(a.x, b.x), mul(a.y, b.y)), mul(a.z, b.z)); }

}  // namespace

// The baseline x86-64 build has no FMA instruction, so std::fma is a call into libm (21 of
// them here: 60% of this function's time in a render profile). A clone for CPUs with FMA,
// picked at load time, inlines them. Both compute the same correctly rounded std::fma, but GCC
// also contracts other a·b + c of the FMA clone into fused operations (C++ has no ISO
// contraction default in GCC), so the clones may differ in the last bit of the non-error-free
// parts (measured: d_c on one stress-table row; renders unchanged); both keep the
// double-double precision argued above.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("fma", "default")))
#endif
RayLightGeometry ray_light_geometry(Vec3 eye, Vec3 dir_in, Vec3 light, Vec3 axis) {
  RayLightGeometry g;
  // w = eye - light, exact as double-doubles.
  const Vec3DD w{two_sum(eye.x, -light.x), two_sum(eye.y, -light.y), two_sum(eye.z, -light.z)};
  g.d_light = std::sqrt(dot(w, w).hi);
  // dir / |dir| in double-double.
  const Vec3DD d0{{dir_in.x, 0}, {dir_in.y, 0}, {dir_in.z, 0}};
  const DD inv_len = recip(sqrt_dd(dot(d0, d0)));
  const Vec3DD d{mul(d0.x, inv_len), mul(d0.y, inv_len), mul(d0.z, inv_len)};
  const Vec3 dir{d.x.hi, d.y.hi, d.z.hi};
  // Foot of the perpendicular: eye + x_h·dir - light ⊥ dir.
  const DD xh = neg(dot(w, d));
  g.x_h = xh.hi;
  g.x_h_lo = xh.lo;
  const Vec3DD f{add(w.x, mul(xh, d.x)), add(w.y, mul(xh, d.y)), add(w.z, mul(xh, d.z))};
  const double h = sqrt_dd(dot(f, f)).hi;
  g.d_el = dot(axis, dir);
  const double h_floor = std::max(1e-13 * g.d_light, 1e-200);
  if (h > h_floor) {
    g.h = h;
    const Vec3 n{f.x.hi / h, f.y.hi / h, f.z.hi / h};
    g.d_c = dot(axis, n);
  } else {
    // The light lies on the ray's line: any n ⊥ dir will do; take the one closest to the axis
    // so that d_el² + d_c² = 1 as for any n in the plane of dir and axis.
    g.h = h_floor;
    const Vec3 n = axis - g.d_el * dir;
    const double ln = length(n);
    g.d_c = ln > 1e-12 ? ln : 0.0;  // axis ∥ ray: every perpendicular n gives axis·n = 0
  }
  return g;
}

double ray_light_u(const RayLightGeometry& g, double t) {
  // (t - x_h)/h with x_h = x_h + x_h_lo: the difference is exact to a rounding of its own.
  const DD diff = add(two_sum(t, -g.x_h), {-g.x_h_lo, 0});
  return (diff.hi + diff.lo) / g.h;
}

}  // namespace haze::airlight
