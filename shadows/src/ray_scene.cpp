// RayScene: the one translation unit that talks to Embree.
#include "haze/shadows/ray_scene.hpp"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>

namespace haze::shadows {

namespace {

// Embree reports errors through this callback; the first message is kept and thrown by the
// code that made the failing call.
struct ErrorState {
  std::mutex mutex;
  std::string first;
};

void embree_error(void* user, RTCError code, const char* message) {
  auto* state = static_cast<ErrorState*>(user);
  std::lock_guard lock(state->mutex);
  if (state->first.empty())
    state->first = "Embree error " + std::to_string(static_cast<int>(code)) + ": " +
                   (message ? message : "(no message)");
}

float to_float_far(double t) {
  return std::isinf(t) ? std::numeric_limits<float>::infinity() : static_cast<float>(t);
}

// One Embree ray in single precision, all masks on.
RTCRay single_ray(const Ray& ray, double t_min, double t_max) {
  RTCRay r{};
  r.org_x = static_cast<float>(ray.origin.x);
  r.org_y = static_cast<float>(ray.origin.y);
  r.org_z = static_cast<float>(ray.origin.z);
  r.dir_x = static_cast<float>(ray.dir.x);
  r.dir_y = static_cast<float>(ray.dir.y);
  r.dir_z = static_cast<float>(ray.dir.z);
  r.tnear = static_cast<float>(t_min);
  r.tfar = to_float_far(t_max);
  r.mask = 0xffffffffu;
  return r;
}

// Lane i of a 16-wide Embree ray (single precision, all masks on, id = i).
void set_lane(RTCRay16& r, int i, Vec3 origin, Vec3 dir, float t_near, float t_far) {
  r.org_x[i] = static_cast<float>(origin.x);
  r.org_y[i] = static_cast<float>(origin.y);
  r.org_z[i] = static_cast<float>(origin.z);
  r.dir_x[i] = static_cast<float>(dir.x);
  r.dir_y[i] = static_cast<float>(dir.y);
  r.dir_z[i] = static_cast<float>(dir.z);
  r.tnear[i] = t_near;
  r.tfar[i] = t_far;
  r.time[i] = 0;
  r.mask[i] = 0xffffffffu;
  r.id[i] = static_cast<unsigned>(i);
  r.flags[i] = 0;
}

}  // namespace

bool Sphere::roots(const Vec3& origin, const Vec3& dir, double& t0, double& t1) const {
  // |o' + t d'|² = 1 with o' = A(o − c), d' = A d: a t² + 2 b t + c = 0.
  const Vec3 o = local(origin - centre), d = local(dir);
  const double a = dot(d, d), b = dot(o, d), c = dot(o, o) - 1;
  const double disc = b * b - a * c;
  if (!(a > 0) || !(disc >= 0)) return false;
  // The root without cancellation first, the other from the product of the roots, c/a.
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {
    t0 = t1 = 0;
    return true;
  }
  t0 = q / a;
  t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  return true;
}

double Sphere::first_hit(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const {
  double t0, t1;
  if (!roots(origin, dir, t0, t1)) return std::numeric_limits<double>::infinity();
  if (t0 > t_min && t0 < t_max) return t0;
  if (t1 > t_min && t1 < t_max) return t1;
  return std::numeric_limits<double>::infinity();
}

struct RayScene::Impl {
  ErrorState errors;
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::size_t triangles = 0;
  // The exact spheres and their object indices, tested outside Embree.
  std::vector<std::pair<std::uint32_t, Sphere>> spheres;

  // The nearest sphere hit in (t_min, t_max): its t (+∞ for none) and object index.
  double nearest_sphere(const Ray& ray, double t_min, double t_max, std::uint32_t& object) const {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [id, sphere] : spheres) {
      const double t = sphere.first_hit(ray.origin, ray.dir, t_min, std::min(t_max, best));
      if (t < best) best = t, object = id;
    }
    return best;
  }
  bool sphere_blocks(const Ray& ray, double t_min, double t_max) const {
    for (const auto& entry : spheres)
      if (std::isfinite(entry.second.first_hit(ray.origin, ray.dir, t_min, t_max))) return true;
    return false;
  }
  // The hit of the sphere `object` at t on the ray: the exact outward normal.
  Hit sphere_hit(const Ray& ray, double t, std::uint32_t object) const {
    Hit hit;
    hit.t = t;
    hit.object = object;
    for (const auto& [id, sphere] : spheres)
      if (id == object)
        hit.normal = haze::normalized(sphere.world_normal(sphere.local(ray.origin + t * ray.dir - sphere.centre)));
    return hit;
  }

  void check(const char* what) {
    std::lock_guard lock(errors.mutex);
    if (!errors.first.empty()) throw std::runtime_error(std::string(what) + ": " + errors.first);
  }

  bool enumerable = false;

  void build(std::span<const TriangleMesh> meshes) {
    device = rtcNewDevice(nullptr);
    if (!device)
      throw std::runtime_error("Embree: cannot create a device (error " +
                               std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(device, embree_error, &errors);
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, enumerable ? RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION
                                       : RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    for (std::size_t m = 0; m < meshes.size(); ++m) {
      const TriangleMesh& mesh = meshes[m];
      if (mesh.sphere) {
        spheres.emplace_back(static_cast<std::uint32_t>(m), *mesh.sphere);
        continue;
      }
      RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
          mesh.positions.size()));
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
          mesh.triangles.size()));
      check("creating a triangle mesh");
      for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
        v[3 * i + 0] = static_cast<float>(mesh.positions[i].x);
        v[3 * i + 1] = static_cast<float>(mesh.positions[i].y);
        v[3 * i + 2] = static_cast<float>(mesh.positions[i].z);
      }
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) idx[3 * i + k] = mesh.triangles[i][k];
      rtcCommitGeometry(geom);
      rtcAttachGeometryByID(scene, geom, static_cast<unsigned>(m));
      rtcReleaseGeometry(geom);
      triangles += mesh.triangles.size();
    }
    rtcCommitScene(scene);
    check("building the ray-tracing scene");
  }

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

RayScene::RayScene() : RayScene(std::span<const TriangleMesh>{}) {}

RayScene::RayScene(std::span<const TriangleMesh> meshes, bool enumerable)
    : m_impl(std::make_unique<Impl>()) {
  m_impl->enumerable = enumerable;
  m_impl->build(meshes);
}

RayScene::~RayScene() = default;
RayScene::RayScene(RayScene&&) noexcept = default;
RayScene& RayScene::operator=(RayScene&&) noexcept = default;

std::size_t RayScene::triangle_count() const { return m_impl->triangles; }
std::size_t RayScene::sphere_count() const { return m_impl->spheres.size(); }

Hit RayScene::intersect(const Ray& ray, double t_min, double t_max) const {
  std::uint32_t sphere = Hit::no_object;
  const double t_sphere = m_impl->nearest_sphere(ray, t_min, t_max, sphere);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh{};
  rh.ray = single_ray(ray, t_min, std::min(t_max, t_sphere));
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(m_impl->scene, &context, &rh);
  Hit hit;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID)
    return std::isfinite(t_sphere) ? m_impl->sphere_hit(ray, t_sphere, sphere) : hit;
  hit.t = rh.ray.tfar;
  hit.object = rh.hit.geomID;
  hit.normal = haze::normalized(Vec3{rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z});
  return hit;
}

bool RayScene::occluded(const Ray& ray, double t_min, double t_max) const {
  if (m_impl->sphere_blocks(ray, t_min, t_max)) return true;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRay r = single_ray(ray, t_min, t_max);
  rtcOccluded1(m_impl->scene, &context, &r);
  // Embree sets tfar to -∞ when the ray is blocked.
  return r.tfar < 0;
}

void RayScene::occluded_packet(Vec3 origin, const Vec3* dirs, const double* t_far, int n,
                               bool* blocked) const {
  const double t_near = light_clearance(origin);
  // A 16-wide packet only pays when several lanes are busy.
  if (n <= 4) {
    for (int i = 0; i < n; ++i)
      blocked[i] = t_far[i] > t_near && occluded(Ray{origin, dirs[i]}, t_near, t_far[i]);
    return;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRay16 r;
  alignas(64) int valid[16];
  bool by_sphere[16] = {};
  for (int i = 0; i < 16; ++i) {
    const bool on = i < n;
    const bool clear = on && t_far[i] > t_near;
    by_sphere[i] = clear && m_impl->sphere_blocks(Ray{origin, dirs[i]}, t_near, t_far[i]);
    valid[i] = clear && !by_sphere[i] ? -1 : 0;
    set_lane(r, i, origin, on ? dirs[i] : Vec3{0, 0, 1}, static_cast<float>(t_near),
             clear ? to_float_far(t_far[i]) : 0.f);
  }
  rtcOccluded16(valid, m_impl->scene, &context, &r);
  for (int i = 0; i < n; ++i) blocked[i] = by_sphere[i] || (valid[i] != 0 && r.tfar[i] < 0);
}

namespace {

// The context of all_crossings and all_crossings_packet: Embree's context first, so the filter
// can cast back; one output per ray, found by the ray's id (Embree may call the filter with the
// packet's width or, after switching to single-ray traversal, N = 1; a single ray has id 0).
struct CrossingContext {
  RTCIntersectContext base;
  std::vector<RayScene::Crossing>* const* outs;
};

// Records every candidate hit and rejects it, so that traversal goes on to the next one.
void record_crossing(const RTCFilterFunctionNArguments* args) {
  auto* context = reinterpret_cast<CrossingContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    context->outs[RTCRayN_id(args->ray, args->N, i)]->push_back(
        {RTCHitN_geomID(args->hit, args->N, i), RTCHitN_primID(args->hit, args->N, i),
         RTCRayN_tfar(args->ray, args->N, i)});
    args->valid[i] = 0;
  }
}

}  // namespace

void RayScene::all_crossings(const Ray& ray, double t_min, double t_max,
                             std::vector<Crossing>& out) const {
  if (!m_impl->enumerable)
    throw std::logic_error("RayScene::all_crossings needs a scene built with enumerable = true");
  std::vector<Crossing>* const outs[1] = {&out};
  CrossingContext context;
  rtcInitIntersectContext(&context.base);
  context.base.filter = record_crossing;
  context.outs = outs;
  RTCRay r = single_ray(ray, t_min, t_max);  // id 0
  rtcOccluded1(m_impl->scene, &context.base, &r);
}

void RayScene::all_crossings_packet(const Ray* rays, const double* t_min, const double* t_max,
                                    int n, std::vector<Crossing>* const* outs) const {
  if (!m_impl->enumerable)
    throw std::logic_error("RayScene::all_crossings_packet needs a scene built with enumerable = true");
  CrossingContext context;
  rtcInitIntersectContext(&context.base);
  context.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  context.base.filter = record_crossing;
  context.outs = outs;
  RTCRay16 r;
  alignas(64) int valid[16];
  for (int i = 0; i < 16; ++i) {
    const bool on = i < n && t_max[i] >= t_min[i];
    const Ray& ray = rays[i < n ? i : 0];
    valid[i] = on ? -1 : 0;
    set_lane(r, i, ray.origin, ray.dir, on ? static_cast<float>(t_min[i]) : 0.f,
             on ? to_float_far(t_max[i]) : 0.f);
  }
  rtcOccluded16(valid, m_impl->scene, &context.base, &r);
}

void RayScene::intersect_packet(const Ray* rays, int n, Hit* hits) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  RTCRayHit16 rh;
  alignas(64) int valid[16];
  double t_sphere[16];
  std::uint32_t sphere[16];
  for (int i = 0; i < 16; ++i) {
    const bool on = i < n;
    valid[i] = on ? -1 : 0;
    const Ray& r = rays[on ? i : 0];
    t_sphere[i] = on ? m_impl->nearest_sphere(r, 0, std::numeric_limits<double>::infinity(), sphere[i])
                     : std::numeric_limits<double>::infinity();
    set_lane(rh.ray, i, r.origin, r.dir, 0.f, to_float_far(t_sphere[i]));
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect16(valid, m_impl->scene, &context, &rh);
  for (int i = 0; i < n; ++i) {
    Hit hit;
    if (rh.hit.geomID[i] != RTC_INVALID_GEOMETRY_ID) {
      hit.t = rh.ray.tfar[i];
      hit.object = rh.hit.geomID[i];
      hit.normal = haze::normalized(Vec3{rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]});
    } else if (std::isfinite(t_sphere[i])) {
      hit = m_impl->sphere_hit(rays[i], t_sphere[i], sphere[i]);
    }
    hits[i] = hit;
  }
}

bool RayScene::shadow_ray(Vec3 light, Vec3 point, Vec3& dir, double& t_far) {
  const Vec3 q = point - light;
  const double d = haze::length(q);
  t_far = 0;
  if (!(d > 0)) return false;
  dir = (1.0 / d) * q;
  t_far = d * (1 - 1e-4);
  return true;
}

bool RayScene::segment_occluded(Vec3 light, Vec3 point) const {
  Vec3 dir;
  double t_far = 0;
  if (!shadow_ray(light, point, dir, t_far)) return false;
  const double t_near = light_clearance(light);
  return t_far > t_near && occluded(Ray{light, dir}, t_near, t_far);
}

}  // namespace haze::shadows
