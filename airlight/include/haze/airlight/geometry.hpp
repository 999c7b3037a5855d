#pragma once
// Geometry of one view ray and one point light (seed paper Table 1, eq. 3-7).
#include "haze/base/vec3.hpp"

namespace haze::airlight {

// Parameters of the air-light integral that depend only on the ray and the light.
// The ray is x(t) = eye + t·dir with |dir| = 1; the light sits at `light` with unit `axis`.
struct RayLightGeometry {
  double h = 0;       // distance from the light to the ray's line (scene units), ≥ h_floor
  double x_h = 0;     // ray parameter t of the foot of the perpendicular
  double x_h_lo = 0;  // rounding error of x_h (x_h + x_h_lo is the foot to ~1e-32 relative)
  double d_el = 0;    // axis · dir (paper d_el)
  double d_c = 0;     // axis · n, n the unit vector from the light to the foot (paper d_c)
  double d_light = 0; // |eye - light|
};

// Computes the geometry. When the light lies on the ray's line (h below the rounding
// noise of its computation, 1e-13·|eye - light|), h is set to that floor and n to any unit
// vector perpendicular to dir: the integral is then finite and equals that of a light
// displaced by h_floor, which differs from the true (possibly divergent) value only on
// segments that pass through the light. dir need not be unit length (it is normalised here in
// double-double, so that h keeps its relative precision for rays passing close to the light);
// axis must be unit length.
RayLightGeometry ray_light_geometry(Vec3 eye, Vec3 dir, Vec3 light, Vec3 axis);

// u = (t - x_h)/h, with the difference t - x_h formed from x_h's double-double value.
double ray_light_u(const RayLightGeometry& geometry, double t);

}  // namespace haze::airlight
