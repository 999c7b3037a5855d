#pragma once
// Shadow volumes of a point light: the exact lit intervals of view rays.
//
// A point P is in shadow when the segment light→P crosses a triangle. The shadowed region of
// one triangle is the convex, semi-infinite frustum behind it, bounded by the triangle and by
// three "side quads": for each edge (a, b), the points light + λ(p − light), λ ≥ 1, p on the
// edge. The shadow of a whole scene is the union of these frusta, and its boundary is made of
// side quads only (a view ray cannot cross a triangle before the surface it hits). A side
// quad lies on the union's boundary only where exactly one side of it is covered, so an edge
// contributes its quad when its adjacent triangles all lie on the same side of the plane
// through the light and the edge: silhouette edges of closed meshes, border edges of open
// ones, the single edge of a lone triangle. Edges between two triangles on opposite sides
// (inside a shadow) and triangles seen edge-on from the light contribute nothing. The test is
// geometric, so it needs no consistent orientation and works the same on closed, open and
// non-manifold meshes; vertices are welded by exact position first, so meshes stored with
// split vertices (per-face normals) keep their interior edges out of the volume.
//
// For a view ray, Embree finds the side quads it crosses (candidates, single precision); each
// crossing is then placed exactly, in double precision, where the ray meets the plane through
// the light and the edge. The crossings split [0, t_max] into pieces of constant visibility;
// one shadow ray per piece (at a point inside it, in free space away from every boundary) decides
// whether it is lit. So a wrong or duplicated candidate only splits a piece in two with the
// same visibility, and no error carries over from one piece to the next (a count of
// entries and exits would carry any miscount to the end of the ray).
//
// Quads extend to 32^8 ≈ 1.1e12 times the scene's radius around the light, in 9 shells of
// growing size so that each stays accurate in single precision at its own scale (the first
// shell, out to twice the scene's radius, in its own Embree scene); crossings
// farther than that are not resolved (for σt = 0 their share of the integral is below 1e-12).
// Building is O(T) in the triangle count T (hashing), one Embree scene per light.
//
// Exact spheres (TriangleMesh::sphere, ellipsoids under their affine map) have no side quads:
// the shadow of a sphere seen from a point light outside it is bounded by its tangent cone
// (apex at the light, axis through the centre, half-angle asin(r/|c − light|); an affine image
// of it for an ellipsoid, computed in the unit sphere's coordinates, where the ray keeps its
// parameter t). The ray's crossings with the cone's forward nappe, the roots of a quadratic in
// t, are added to the boundaries in double precision; crossings between the light and the
// tangent circle, where the cone bounds no shadow, only split a piece in two with the same
// visibility. A light inside or on a sphere adds no boundary (all outside is in its shadow,
// which the shadow rays find). Cost: linear in the number of spheres per ray.
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "haze/shadows/intervals.hpp"
#include "haze/shadows/ray_scene.hpp"

namespace haze::shadows {

class ShadowVolumes {
 public:
  // Builds the volumes of the light at `light` over `meshes`; `scene` is the ray-tracing scene
  // of the same meshes (used for the shadow rays) and must outlive this object.
  ShadowVolumes(const RayScene& scene, std::span<const TriangleMesh> meshes, Vec3 light);
  ~ShadowVolumes();
  ShadowVolumes(ShadowVolumes&&) noexcept;

  Vec3 light() const { return m_light; }
  // Number of silhouette edges (side quads).
  std::size_t silhouette_edges() const { return m_edges.size(); }
  // Number of sphere shadow cones (spheres the light is outside of).
  std::size_t shadow_cones() const { return m_cones.size(); }
  // Replaces `out` with the lit intervals of [0, t_max] of the ray (|dir| = 1; t_max may be
  // +∞). `scratch` is reused between calls. Thread-safe.
  void lit_intervals(const Ray& ray, double t_max, std::vector<Interval>& out,
                     std::vector<RayScene::Crossing>& scratch) const;
  // The same for up to RayScene::packet_size rays at once (*outs[i] for rays[i], t_max[i]):
  // the side quads are enumerated for all of them as one Embree packet (coherent rays, such
  // as the camera rays of a 4×4 pixel block, share the traversal), then each ray's pieces are
  // classified as above. scratch[i] is reused between calls. For a given set of rays the result
  // does not depend on the thread or the call order; it equals lit_intervals() ray by ray up
  // to candidates Embree's packet and single-ray kernels report differently within single
  // precision of a quad's edge.
  void lit_intervals_packet(const Ray* rays, const double* t_max, int n,
                            std::vector<Interval>* const* outs,
                            std::vector<RayScene::Crossing>* scratch) const;

 private:
  // Boundaries from the crossings (the first near_count from the first shell), the pieces
  // between them and one shadow ray each: the lit intervals into `out`.
  void classify(const Ray& ray, double t_max, const std::vector<RayScene::Crossing>& crossings,
                std::size_t near_count, std::vector<Interval>& out) const;
  // classify() for the rays of a packet, their shadow rays traced 16 at a time across rays.
  void classify_packet(const Ray* rays, const double* t_max, int n,
                       std::vector<RayScene::Crossing>* crossings, const std::size_t* near_count,
                       std::vector<Interval>* const* outs) const;
  // The sorted boundaries 0 = b_0 < ... < b_m = t_max of a ray from its crossings.
  void boundaries(const Ray& ray, double t_max, const std::vector<RayScene::Crossing>& crossings,
                  std::size_t near_count, std::vector<double>& bounds) const;
  // The parts of [0, t_max] (t_max > 0) farther from the light than m_inner_radius, the only
  // ones that can cross the far shells: ranges [lo[k], hi[k]], k = 0, 1, empty where hi < lo.
  void far_ranges(const Ray& ray, double t_max, double lo[2], double hi[2]) const;
  // The shadow ray that decides the piece [t0, t1]: direction from the light and length.
  void probe(const Ray& ray, double t0, double t1, Vec3& dir, double& t_far) const;
  struct Edge {
    Vec3 a, b;       // the edge's end points (double precision, as in the mesh)
    Vec3 normal;     // (a - light) × (b - light): the plane through the light and the edge
  };
  // The tangent cone of an exact sphere, in the sphere's unit coordinates (A = to_unit).
  struct Cone {
    Sphere sphere;
    Vec3 apex;     // the light, A(light − c)
    Vec3 axis;     // unit, from the apex towards the centre: −apex/|apex|
    double cos2;   // cos² of the half-angle: 1 − 1/|apex|²
  };
  // Appends to `bounds` the ray's crossings with the cones in (0, t_max).
  void cone_crossings(const Ray& ray, double t_max, std::vector<double>& bounds) const;
  const RayScene& m_scene;
  Vec3 m_light;
  std::vector<Edge> m_edges;
  std::vector<Cone> m_cones;
  // The side quads, enumerable: the first shell (triangle i ↦ edge i/2), and the far shells
  // (triangle i ↦ edge i/16), traced only where the segment is farther from the light than
  // m_inner_radius, so that rays inside the scene skip their huge triangles.
  RayScene m_quads, m_far_quads;
  double m_inner_radius = 0;
};

}  // namespace haze::shadows
