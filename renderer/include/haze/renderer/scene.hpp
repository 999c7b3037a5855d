#pragma once
// Scenes: what haze renders, loaded from TOML files (format at parse_scene below and in the
// README's "Scene files" section).
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "haze/airlight/cosine_polynomial.hpp"
#include "haze/airlight/piecewise.hpp"
#include "haze/base/vec3.hpp"
#include "haze/input/limits.hpp"
#include "haze/shadows/ray_scene.hpp"

namespace haze::renderer {

// Limits of what a scene may ask for. Each is checked while parsing and reported as a
// SceneError naming the file, line and column of the value that exceeds it (load_scene: the
// file alone), instead of an allocation failure during the render.
// Width and height of the image, each, in pixels.
inline constexpr long long max_image_side = 65536;
// Pixels of the image, width × height (8192 × 8192; the float buffers take about 52 bytes each).
inline constexpr long long max_image_pixels = 1LL << 26;
// Triangles of all objects together (16.8 M; a sphere with the most segments, 4096, fits).
inline constexpr std::size_t max_scene_triangles = std::size_t{1} << 24;
// Highest polynomial order of a phase function or light distribution (coefficients − 1).
inline constexpr int max_polynomial_order = input::max_order;
// Largest scene file and distribution file (`haze fit` output) read, in bytes (64 MiB).
inline constexpr std::uintmax_t max_scene_file_bytes = input::max_file_bytes;
// Largest mesh file read, in bytes (2 GiB: an ASCII OBJ of about max_scene_triangles).
inline constexpr std::uintmax_t max_mesh_file_bytes = std::uintmax_t{2} << 30;
// One value per colour channel R, G, B (computed independently, as in the paper).
using Rgb = std::array<double, 3>;

// Pinhole camera. vfov is the full vertical field of view in degrees (0, 180).
struct Camera {
  Vec3 position{0, 1, 6};
  Vec3 look_at{0, 1, 0};
  Vec3 up{0, 1, 0};
  double vfov = 45;
  int width = 320;
  int height = 240;
};

// Homogeneous medium: scattering and absorption coefficients in 1/length per channel and a
// phase function Φ(μ) in 1/sr (conventions §1).
struct Medium {
  Rgb sigma_s{0.1, 0.1, 0.1};
  Rgb sigma_a{0, 0, 0};
  airlight::PiecewiseCosine phase = airlight::phase::isotropic();
  std::string phase_name = "isotropic";  // as written in the scene, for metadata
  Rgb sigma_t() const { return {sigma_s[0] + sigma_a[0], sigma_s[1] + sigma_a[1], sigma_s[2] + sigma_a[2]}; }
};

// Point light: radiant intensity I (W/sr) per channel times D(ς), ς = axis·(x - position)/d.
struct PointLight {
  Vec3 position{0, 3, 0};
  Rgb intensity{1, 1, 1};
  Vec3 axis{0, -1, 0};  // unit
  airlight::PiecewiseCosine distribution;  // D, dimensionless; isotropic is 1; may be compact
  std::string distribution_name = "isotropic";
  std::string name;  // a glTF light's name (TOML lights have none)
};

// An object in world space (triangles, or an exact sphere: mesh.sphere) with a Lambertian
// albedo per channel.
struct Object {
  std::string shape;  // "plane", "box", "sphere", "mesh"
  shadows::TriangleMesh mesh;
  Rgb albedo{0.8, 0.8, 0.8};
};

// A file a scene read besides itself (a mesh, a distribution file): its name as written in the
// scene (relative to the scene's folder) and the 64-bit FNV-1a hash of its bytes.
struct SceneInput {
  std::string name;
  std::uint64_t hash = 0;
};

struct Scene {
  std::string source;  // the file it was read from (or the name given to parse_scene)
  std::vector<SceneInput> inputs;  // the files it read, in the order first read, each once
  std::vector<std::string> notes;  // what an imported file had that haze ignores, one line each
  Camera camera;
  Medium medium;
  std::vector<PointLight> lights;
  std::vector<Object> objects;
  Rgb background{0, 0, 0};  // radiance of rays that escape, before attenuation
};

// A scene that could not be read. what() lists every problem found, one per entry, each as
//   file:line:col: error: message; what was expected
//   <the offending line>
//   <caret under the column>
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(const std::string& text) : std::runtime_error(text) {}
};

// Reads a scene file to render. Relative paths inside it (meshes, distribution files) are
// relative to the file's directory. Throws SceneError, also for a file that is empty (nothing
// but blanks and comments) or has no [[light]] (it would render the background alone); a file
// not named .toml that is not TOML is called so.
Scene load_scene(const std::filesystem::path& file);

// Parses scene text. `source_name` is used in messages; `base_dir` resolves relative paths.
// Unlike load_scene, accepts a scene without lights (tests build scenes piece by piece).
//
// Tables and keys (all optional; a scene names only what it uses):
//   include = "scene.gltf" (or .glb): read first by read_gltf; the keys below add to it, and a
//              [[light]] with gltf = "NAME" changes the glTF light of that name
//   [camera]   position, look_at, up ([x, y, z]), vfov (degrees), resolution ([w, h])
//   [medium]   sigma_s, sigma_a (number or [r, g, b], 1/length; defaults 0.1 and 0),
//              phase = "isotropic" | "rayleigh" | "hazy-mie" | "murky-mie"
//                    | {legendre = [a0, a1, ...]}   Φ = (1/4π) Σ a_n P_n(μ)
//                    | {power = [p0, p1, ...]}      Φ = (1/4π) Σ p_n μ^n
//                    | {hg = g, order = N} | {hg = g, tol = 1e-4} (truncated Henyey-Greenstein)
//                    | {pieces = [...]} | {file = "phase.json"} (`haze fit --phase` output)
//              (the grammar shared with haze airlight: haze/input/grammar.hpp)
//   background = number or [r, g, b] (radiance; default black)
//   [[light]]  position, intensity (W/sr, number or [r, g, b]), axis,
//              distribution = "isotropic" | "light-ball" | {spot = n} (ς^n, n even)
//                           | {legendre = [b0, b1, ...]} | {power = [...]} | {pieces = [...]}
//                           | {file = "profile.json"} (`haze fit` output: legendre_b, and
//                             intensity.watt_per_sr as the default intensity; a file without
//                             "intensity" is refused unless the light gives intensity)
//   [[object]] shape = "plane" | "box" | "sphere" | "mesh", albedo (number or [r, g, b]),
//              translate [x, y, z], rotate [x, y, z] (degrees about x, then y, then z),
//              scale (number or [x, y, z]); plane: size [x, z] (in the y = 0 plane, normal +y);
//              box: size (number or [x, y, z], centred); sphere: radius (exact, an ellipsoid
//              under a non-uniform scale), or with segments = N the tessellated sphere;
//              mesh: file (OBJ, PLY, OFF, STL; polygons are fan-triangulated)
// Scale applies first, then rotation, then translation.
Scene parse_scene(std::string_view text, const std::string& source_name,
                  const std::filesystem::path& base_dir);

// glTF 2.0 (README "glTF scenes"): meshes with their node transforms (one object per
// triangle primitive), the first perspective camera (yfov; aspectRatio sets a 480-pixel-high
// resolution), KHR_lights_punctual point and spot lights (intensity in candela converted at
// gltf_lumens_per_watt, times the colour; spots with gltf_spot), baseColorFactor as the
// Lambertian albedo. Any other feature present is listed in Scene::notes, once by name. Errors
// name the file and the JSON pointer of the element: "s.gltf: error: /nodes/2/mesh: expected
// a mesh index below 1, got 5". Throws SceneError.
Scene load_gltf(const std::filesystem::path& file);
// Candela per W/sr: 683 lm/W, the conversion of haze fit (fit/distribution_file.hpp).
inline constexpr double gltf_lumens_per_watt = 683.0;
// The angular falloff glTF defines for a spot light of inner and outer cone angles (radians):
// D(ς) = clamp((ς − cos outer)/max(0.001, cos inner − cos outer), 0, 1)², exactly, as two
// pieces (a quadratic ramp and 1).
airlight::PiecewiseCosine gltf_spot(double inner, double outer);
// What reading a glTF file found besides the scene: the files it read and what it ignored.
struct GltfImport {
  std::vector<std::filesystem::path> files;
  std::set<std::string> ignored;
  std::size_t triangles = 0;  // read so far (the scene limit applies to the sum)
  std::vector<std::string> notes(const std::string& file) const;
};
// Appends the glTF file's objects, lights and camera to `scene`. Throws SceneError.
void read_gltf(const std::filesystem::path& file, Scene& scene, GltfImport& report);

// Triangle meshes of all objects, in order (object i is RayScene object i).
std::vector<shadows::TriangleMesh> scene_meshes(const Scene& scene);

namespace detail {
// Reads a polygon-soup mesh file (CGAL's readers) and fan-triangulates it. Throws
// std::runtime_error with a one-line reason on failure.
shadows::TriangleMesh read_mesh_file(const std::filesystem::path& file);
// Unit primitives before the object's transform.
shadows::TriangleMesh plane_mesh(double size_x, double size_z);
shadows::TriangleMesh box_mesh(Vec3 size);
shadows::TriangleMesh sphere_mesh(double radius, int segments);
}  // namespace detail

}  // namespace haze::renderer
