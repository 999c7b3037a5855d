#pragma once
// Ray queries against the scene's triangles (Embree 3 behind project types).
//
// A RayScene is built once from triangle meshes and is then read-only: intersect() and
// occluded() may be called from any number of threads at once. Embree works in single
// precision, so positions and distances are exact to about 1e-7 relative to the scene size.
#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "haze/base/vec3.hpp"

namespace haze::shadows {

// A ray origin + t·dir; dir must be unit length for distances to be in scene units.
struct Ray {
  Vec3 origin;
  Vec3 dir;
};

// An exact sphere under an affine map (an ellipsoid when the scale is not uniform): the points x
// with |A·(x − centre)| = 1, A = `to_unit` (its rows), an invertible 3×3 matrix. A sphere of
// radius r is A = I/r. Intersected analytically in double precision, outward normal Aᵀ·A·(x − c).
struct Sphere {
  Vec3 centre;
  std::array<Vec3, 3> to_unit{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  // A·v, and Aᵀ·u.
  Vec3 local(Vec3 v) const { return {dot(to_unit[0], v), dot(to_unit[1], v), dot(to_unit[2], v)}; }
  Vec3 world_normal(Vec3 u) const { return u.x * to_unit[0] + u.y * to_unit[1] + u.z * to_unit[2]; }
  // The roots t0 ≤ t1 of |A(o + t·d − c)| = 1 for a ray; false when the line misses.
  bool roots(const Vec3& origin, const Vec3& dir, double& t0, double& t1) const;
  // The smallest root in (t_min, t_max), or +∞.
  double first_hit(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const;
};

// An indexed triangle mesh in world space (scene units), or an exact sphere: when `sphere` is
// set, the object is that sphere and has no positions or triangles.
struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::optional<Sphere> sphere;
};

// The closest intersection of a ray. object is the index of the mesh in the list given to
// the RayScene, or no_object when the ray escapes (then t = +∞).
struct Hit {
  static constexpr std::uint32_t no_object = 0xffffffffu;
  double t = std::numeric_limits<double>::infinity();
  Vec3 normal;  // unit geometric normal, oriented by the triangle's winding (not flipped)
  std::uint32_t object = no_object;
  bool hit() const { return object != no_object; }
};

// Spheres (TriangleMesh::sphere) are not given to Embree: every query tests each of them
// analytically in double precision (cost linear in their number; meant for a few spheres), and
// all_crossings() does not report them (side-quad scenes have none).
class RayScene {
 public:
  // An empty scene: every ray escapes.
  RayScene();
  // Builds the acceleration structure over the meshes; mesh i is reported as object i.
  // `enumerable` enables all_crossings() (an Embree filter callback, slightly slower for the
  // other queries). Throws std::runtime_error with Embree's message if Embree reports an error.
  explicit RayScene(std::span<const TriangleMesh> meshes, bool enumerable = false);
  ~RayScene();
  RayScene(RayScene&&) noexcept;
  RayScene& operator=(RayScene&&) noexcept;

  // Closest hit with t in (t_min, t_max). A sphere's t and normal are exact in double precision.
  Hit intersect(const Ray& ray, double t_min = 0,
                double t_max = std::numeric_limits<double>::infinity()) const;
  // True if any triangle is hit with t in (t_min, t_max).
  bool occluded(const Ray& ray, double t_min = 0,
                double t_max = std::numeric_limits<double>::infinity()) const;
  // Shadow rays leave a point light at this distance, so that the surface a light sits on
  // (a lamp mounted on a wall, a light on the ground) does not block its own rays: single
  // precision puts the light a rounding error behind that surface for half the directions.
  // Occluders closer to the light than this are ignored.
  static double light_clearance(Vec3 light) {
    return 1e-5 * std::max({1.0, std::abs(light.x), std::abs(light.y), std::abs(light.z)});
  }
  // True if the segment from a point light at `light` to `point` is blocked. The last
  // 1e-4 of the segment's length is not tested, so a point on a surface does not shadow
  // itself, nor the first light_clearance(light). A point at the light is never blocked.
  bool segment_occluded(Vec3 light, Vec3 point) const;
  // The shadow ray segment_occluded traces (before the light's clearance): dir from the light
  // towards `point` and t_far 1e-4 of the distance short of it. False, with t_far = 0 (never
  // blocked) and dir left as it is, for a point at the light.
  static bool shadow_ray(Vec3 light, Vec3 point, Vec3& dir, double& t_far);

  // Up to packet_size shadow rays from one light traced as one Embree packet (rays from a
  // point light are coherent): blocked[i] = occluded(Ray{light, dirs[i]},
  // light_clearance(light), t_far[i]) for i < n. t_far[i] may be +∞; t_far[i] not beyond the
  // clearance is never blocked. Up to four rays are traced one by one (a packet does not pay).
  static constexpr int packet_size = 16;
  void occluded_packet(Vec3 origin, const Vec3* dirs, const double* t_far, int n,
                       bool* blocked) const;

  // One crossing of a ray with a triangle: mesh index, triangle index within the mesh, and
  // Embree's single-precision distance along the ray.
  struct Crossing {
    std::uint32_t object = 0;
    std::uint32_t triangle = 0;
    double t = 0;
  };
  // Appends to `out` every triangle the ray crosses with t in [t_min, t_max], in no
  // particular order; a triangle may be reported more than once (Embree may store it in
  // several leaves). Needs a scene built with enumerable = true (else throws std::logic_error).
  void all_crossings(const Ray& ray, double t_min, double t_max, std::vector<Crossing>& out) const;
  // all_crossings for up to packet_size rays (any origins) traced as one Embree packet: for
  // i < n, appends to *outs[i] the crossings of rays[i] with t in [t_min[i], t_max[i]]; a lane
  // with !(t_max[i] >= t_min[i]) is not traced. The candidates are those of all_crossings up
  // to single-precision grazing cases (a ray through a shared edge may report either quad);
  // for a given set of rays the result does not depend on the thread or the call order.
  void all_crossings_packet(const Ray* rays, const double* t_min, const double* t_max, int n,
                            std::vector<Crossing>* const* outs) const;

  // Up to packet_size rays (any origins) as one Embree packet: hits[i] = intersect(rays[i]),
  // with t_min 0 and t_max +∞, for i < n.
  void intersect_packet(const Ray* rays, int n, Hit* hits) const;

  // Number of triangles in the scene (spheres have none).
  std::size_t triangle_count() const;
  // Number of exact spheres.
  std::size_t sphere_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> m_impl;
};

}  // namespace haze::shadows
