// Scene files: TOML parsed by toml++ (the one translation unit that includes it), every
// value checked with its source position so that errors point at the offending text.
#include "haze/renderer/scene.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <toml++/toml.h>

#include "haze/input/diagnostics.hpp"
#include "haze/input/files.hpp"
#include "haze/input/grammar.hpp"
#include "haze/input/reader.hpp"
#include "haze/input/value.hpp"

namespace haze::renderer {

namespace {

namespace al = haze::airlight;


// input::Diagnostics with toml++'s positions.
class Diagnostics : public input::Diagnostics {
 public:
  using input::Diagnostics::Diagnostics;
  using input::Diagnostics::error;
  void error(const toml::source_position& at, std::string message) {
    input::Diagnostics::error({at.line, at.column}, std::move(message));
  }
  void error(const toml::source_region& at, std::string message) { error(at.begin, std::move(message)); }
};

std::optional<double> number_of(const toml::node& n) { return input::Value(n).number(); }

// input::TableReader handing out toml++ nodes (the scene's own tables need toml++'s types).
class TableReader {
 public:
  TableReader(input::Reader& reader, const toml::table& table, std::string path)
      : m_reader(reader, input::Value(table), path), m_table(table) {}

  const toml::node* take(std::string_view key) {
    (void)m_reader.take(key);
    return m_table.get(key);
  }
  std::string key_path(std::string_view key) const { return m_reader.key_path(key); }
  void finish(std::span<const std::string_view> expected, std::span<const std::string_view> known,
              std::string_view unused_reason, std::string_view table_name) {
    m_reader.finish(expected, known, unused_reason, table_name);
  }
  void finish(std::span<const std::string_view> expected, std::string_view table_name) {
    m_reader.finish(expected, table_name);
  }

 private:
  input::TableReader m_reader;
  const toml::table& m_table;
};

class SceneParser {
 public:
  SceneParser(Diagnostics& diag, std::filesystem::path base_dir)
      : m_diag(diag),
        m_reader(input::Syntax::toml, [&diag](input::SourcePosition at, std::string m) { diag.error(at, std::move(m)); }),
        m_base(std::move(base_dir)) {}

  Scene parse(const toml::table& root, const std::string& source) {
    Scene scene;
    scene.source = source;
    m_inputs = &scene.inputs;
    TableReader top(m_reader, root, "");
    std::size_t gltf_lights = 0;
    if (auto* n = top.take("include")) {
      if (!n->is_string() || (std::filesystem::path(n->as_string()->get()).extension() != ".gltf" &&
                              std::filesystem::path(n->as_string()->get()).extension() != ".glb")) {
        fail(*n, "include", "a glTF file name ending in .gltf or .glb (a string)");
      } else {
        const std::filesystem::path file = m_base / n->as_string()->get();
        GltfImport report;
        try {
          read_gltf(file, scene, report);
        } catch (const SceneError& e) {
          m_diag.error(n->source(), std::string("include: ") + e.what());
        }
        for (const auto& f : report.files) {
          try {
            record_input(f.lexically_relative(m_base).string(), input::hash_file(f));
          } catch (const std::exception& e) {
            m_diag.error(n->source(), std::string("include: ") + e.what());
          }
        }
        m_triangles += report.triangles;
        gltf_lights = scene.lights.size();
        for (auto& note : report.notes(file.string())) scene.notes.push_back(std::move(note));
      }
    }
    if (auto* n = top.take("camera")) {
      if (auto* t = table_of(*n, "camera")) camera(*t, scene.camera);
    }
    if (auto* n = top.take("medium")) {
      if (auto* t = table_of(*n, "medium")) medium(*t, scene.medium);
    }
    if (auto* n = top.take("background")) {
      if (auto c = rgb(*n, "background")) scene.background = *c;
    }
    if (auto* n = top.take("light")) {
      for_each_table(*n, "light", [&](const toml::table& t, const std::string& path) {
        // gltf = "NAME": this table changes the included glTF light of that name.
        if (const toml::node* g = t.get("gltf")) {
          std::string names;
          for (std::size_t i = 0; i < gltf_lights; ++i)
            names += (names.empty() ? "\"" : ", \"") + scene.lights[i].name + "\"";
          if (!g->is_string()) {
            fail(*g, path + ".gltf", "the name of a light of the included glTF file (a string)");
            return;
          }
          for (std::size_t i = 0; i < gltf_lights; ++i)
            if (scene.lights[i].name == g->as_string()->get()) {
              scene.lights[i] = light(t, path, scene.lights[i], true);
              return;
            }
          m_diag.error(g->source(), path + ".gltf: no light named \"" + g->as_string()->get() +
                                        "\" in the included glTF file; expected one of: " +
                                        (names.empty() ? std::string("(none: it has no point or spot light)") : names));
          return;
        }
        scene.lights.push_back(light(t, path, PointLight{}, false));
      });
    }
    if (auto* n = top.take("object")) {
      for_each_table(*n, "object", [&](const toml::table& t, const std::string& path) {
        if (auto o = object(t, path)) scene.objects.push_back(std::move(*o));
      });
    }
    static constexpr std::string_view keys[] = {"include", "camera", "medium", "background", "light", "object"};
    top.finish(keys, "the scene");
    return scene;
  }

 private:
  Diagnostics& m_diag;
  input::Reader m_reader;
  std::filesystem::path m_base;
  std::size_t m_triangles = 0;   // triangles of the objects read so far
  std::vector<SceneInput>* m_inputs = nullptr;  // the scene's record of the files it read

  void record_input(const std::string& name, std::uint64_t hash) {
    for (const SceneInput& i : *m_inputs)
      if (i.name == name) return;
    m_inputs->push_back({name, hash});
  }

  void fail(const toml::node& n, const std::string& path, const std::string& expected) {
    m_reader.fail(input::Value(n), path, expected);
  }

  const toml::table* table_of(const toml::node& n, const std::string& path) {
    if (auto* t = n.as_table()) return t;
    fail(n, path, "a table [" + path + "]");
    return nullptr;
  }

  template <class F>
  void for_each_table(const toml::node& n, const std::string& name, F&& f) {
    const toml::array* arr = n.as_array();
    if (!arr || !arr->is_array_of_tables()) {
      fail(n, name, "an array of tables [[" + name + "]]");
      return;
    }
    for (std::size_t i = 0; i < arr->size(); ++i)
      f(*arr->get(i)->as_table(), name + "[" + std::to_string(i) + "]");
  }

  // A finite number in [lo, hi] (open at the ends marked), or nullopt after an error.
  std::optional<double> number(const toml::node& n, const std::string& path, double lo = -HUGE_VAL,
                               double hi = HUGE_VAL, bool open_lo = false,
                               const char* range = nullptr) {
    return m_reader.number(input::Value(n), path, lo, hi, open_lo, range);
  }

  std::optional<long long> integer(const toml::node& n, const std::string& path, long long lo,
                                   long long hi, const std::string& range) {
    return m_reader.integer(input::Value(n), path, lo, hi, range);
  }

  // An array of exactly k finite numbers.
  std::optional<std::vector<double>> numbers(const toml::node& n, const std::string& path,
                                             std::size_t k, const std::string& expected) {
    return m_reader.numbers(input::Value(n), path, k, expected);
  }

  std::optional<Vec3> vec3(const toml::node& n, const std::string& path) {
    auto v = numbers(n, path, 3, "[x, y, z], an array of 3 numbers");
    if (!v) return std::nullopt;
    return Vec3{(*v)[0], (*v)[1], (*v)[2]};
  }

  // A non-zero direction, normalised.
  std::optional<Vec3> direction(const toml::node& n, const std::string& path) {
    auto v = vec3(n, path);
    if (!v) return std::nullopt;
    if (!(haze::length(*v) > 0)) {
      m_diag.error(n.source(), path + ": expected a non-zero direction [x, y, z], got [0, 0, 0]");
      return std::nullopt;
    }
    return haze::normalized(*v);
  }

  // A number (grey) or [r, g, b], all ≥ 0.
  std::optional<Rgb> rgb(const toml::node& n, const std::string& path) {
    const std::string expected = "a number ≥ 0 or [r, g, b], an array of 3 numbers ≥ 0";
    Rgb c{};
    if (auto v = number_of(n)) {
      c = {*v, *v, *v};
    } else if (auto v3 = numbers(n, path, 3, expected)) {
      c = {(*v3)[0], (*v3)[1], (*v3)[2]};
    } else {
      return std::nullopt;
    }
    for (double x : c)
      if (!(x >= 0) || !std::isfinite(x)) {
        m_diag.error(n.source(), path + ": expected " + expected + ", got a negative or non-finite value");
        return std::nullopt;
      }
    return c;
  }

  void camera(const toml::table& t, Camera& cam) {
    TableReader r(m_reader, t, "camera");
    if (auto* n = r.take("position"))
      if (auto v = vec3(*n, r.key_path("position"))) cam.position = *v;
    const toml::node* look = r.take("look_at");
    if (look)
      if (auto v = vec3(*look, r.key_path("look_at"))) cam.look_at = *v;
    const toml::node* up = r.take("up");
    if (up)
      if (auto v = direction(*up, r.key_path("up"))) cam.up = *v;
    if (auto* n = r.take("vfov"))
      if (auto v = number(*n, r.key_path("vfov"), 0, 180, true, "in (0, 180) degrees")) {
        if (*v == 180)
          m_diag.error(n->source(), "camera.vfov: expected a number in (0, 180) degrees, got 180");
        else
          cam.vfov = *v;
      }
    if (auto* n = r.take("resolution")) {
      const toml::array* a = n->as_array();
      const std::string expected = "[width, height], an array of 2 integers in [1, " +
                                   std::to_string(max_image_side) + "]";
      if (!a || a->size() != 2 || !a->get(0)->is_integer() || !a->get(1)->is_integer()) {
        fail(*n, "camera.resolution", expected);
      } else {
        const auto w = a->get(0)->as_integer()->get(), h = a->get(1)->as_integer()->get();
        if (w < 1 || h < 1 || w > max_image_side || h > max_image_side)
          m_diag.error(n->source(), "camera.resolution: expected " + expected + ", got [" +
                                        std::to_string(w) + ", " + std::to_string(h) + "]");
        else if (w * h > max_image_pixels)
          m_diag.error(n->source(), "camera.resolution: expected at most " + std::to_string(max_image_pixels) +
                                        " pixels (width × height, e.g. 8192 × 8192), got " +
                                        std::to_string(w) + " × " + std::to_string(h) + " = " +
                                        std::to_string(w * h));
        else
          cam.width = static_cast<int>(w), cam.height = static_cast<int>(h);
      }
    }
    const Vec3 view = cam.look_at - cam.position;
    if (!(haze::length(view) > 0)) {
      m_diag.error(look ? look->source() : t.source(),
                   "camera.look_at: expected a point different from camera.position");
    } else if (haze::length(haze::cross(haze::normalized(view), cam.up)) < 1e-6) {
      m_diag.error(up ? up->source() : t.source(),
                   "camera.up: expected a direction not parallel to the view direction");
    }
    static constexpr std::string_view keys[] = {"position", "look_at", "up", "vfov", "resolution"};
    r.finish(keys, "[camera]");
  }

  void medium(const toml::table& t, Medium& m) {
    TableReader r(m_reader, t, "medium");
    if (auto* n = r.take("sigma_s"))
      if (auto c = rgb(*n, "medium.sigma_s")) m.sigma_s = *c;
    if (auto* n = r.take("sigma_a"))
      if (auto c = rgb(*n, "medium.sigma_a")) m.sigma_a = *c;
    if (auto* n = r.take("phase"))
      if (auto f = input::read_phase(m_reader, input::Value(*n), "medium.phase", m_files,
                                           input::PowerCheck::former_meaning)) {
        m.phase = std::move(f->f);
        m.phase_name = std::move(f->name);
      }
    static constexpr std::string_view keys[] = {"sigma_s", "sigma_a", "phase"};
    r.finish(keys, "[medium]");
  }

  // Distribution files ({file = "..."}) relative to the scene's folder.
  const input::FileLoader m_files = [this](const std::string& name, std::string& shown) {
    const std::filesystem::path file = m_base / name;
    shown = file.string();
    std::string text = input::read_file_limited(file, max_scene_file_bytes);
    record_input(name, input::fnv1a(text));
    return text;
  };

  // A [[light]] table over `l` (a default light, or an included glTF light: from_gltf).
  PointLight light(const toml::table& t, const std::string& path, PointLight l, bool from_gltf) {
    TableReader r(m_reader, t, path);
    if (from_gltf) (void)r.take("gltf");
    if (auto* n = r.take("position"))
      if (auto v = vec3(*n, r.key_path("position"))) l.position = *v;
    const toml::node* intensity = r.take("intensity");
    if (intensity)
      if (auto c = rgb(*intensity, r.key_path("intensity"))) l.intensity = *c;
    if (auto* n = r.take("axis"))
      if (auto v = direction(*n, r.key_path("axis"))) l.axis = *v;
    if (auto* n = r.take("distribution"))
      if (auto f = input::read_distribution(m_reader, input::Value(*n), r.key_path("distribution"), m_files)) {
        // A fitted profile carries its intensity; the scene's value, when given, wins. A file
        // without one needs the scene's.
        if (!intensity && !from_gltf && f->needs_intensity) {
          m_diag.error(n->source(), r.key_path("distribution") + ": \"" + f->name.substr(5) +
                                        "\" gives no \"intensity\": {\"watt_per_sr\": ...}; expected intensity = I "
                                        "(W/sr, a number or [r, g, b]) in this [[light]], or a file with watt_per_sr");
        } else if (!intensity && f->watt_per_sr >= 0) {
          l.intensity = {f->watt_per_sr, f->watt_per_sr, f->watt_per_sr};
        }
        l.distribution = std::move(f->f);
        l.distribution_name = std::move(f->name);
      }
    static constexpr std::string_view keys[] = {"position", "intensity", "axis", "distribution"};
    static constexpr std::string_view gltf_keys[] = {"gltf", "position", "intensity", "axis", "distribution"};
    if (from_gltf)
      r.finish(gltf_keys, "[[light]]");
    else
      r.finish(keys, "[[light]]");
    return l;
  }

  std::optional<Object> object(const toml::table& t, const std::string& path) {
    static constexpr std::string_view all_keys[] = {"shape", "albedo", "translate", "rotate", "scale",
                                                    "size", "radius", "segments", "file"};
    TableReader r(m_reader, t, path);
    Object o;
    std::optional<shadows::TriangleMesh> mesh;
    const toml::node* shape = r.take("shape");
    const std::string shapes = "shape = \"plane\", \"box\", \"sphere\" or \"mesh\"";
    std::vector<std::string_view> keys = {"shape", "albedo", "translate", "rotate", "scale"};
    if (!shape) {
      m_diag.error(t.source(), "missing key 'shape' in [[object]]; expected " + shapes);
    } else if (!shape->is_string()) {
      fail(*shape, r.key_path("shape"), shapes.substr(8));
    } else {
      o.shape = shape->as_string()->get();
      if (o.shape == "plane") {
        keys.push_back("size");
        double sx = 10, sz = 10;
        if (auto* n = r.take("size")) {
          if (number_of(*n)) {
            if (auto w = number(*n, r.key_path("size"), 0, HUGE_VAL, true, "> 0")) sx = sz = *w;
          } else if (auto v2 = numbers(*n, r.key_path("size"), 2, "a number > 0 or [x, z], an array of 2 numbers > 0")) {
            if ((*v2)[0] > 0 && (*v2)[1] > 0) sx = (*v2)[0], sz = (*v2)[1];
            else m_diag.error(n->source(), r.key_path("size") + ": expected sizes > 0");
          }
        }
        mesh = detail::plane_mesh(sx, sz);
      } else if (o.shape == "box") {
        keys.push_back("size");
        Vec3 s{1, 1, 1};
        if (auto* n = r.take("size")) {
          if (number_of(*n)) {
            if (auto w = number(*n, r.key_path("size"), 0, HUGE_VAL, true, "> 0")) s = {*w, *w, *w};
          } else if (auto v = vec3(*n, r.key_path("size"))) {
            if (v->x > 0 && v->y > 0 && v->z > 0) s = *v;
            else m_diag.error(n->source(), r.key_path("size") + ": expected sizes > 0");
          }
        }
        mesh = detail::box_mesh(s);
      } else if (o.shape == "sphere") {
        keys.push_back("radius");
        keys.push_back("segments");
        double radius = 1;
        if (auto* n = r.take("radius"))
          if (auto v = number(*n, r.key_path("radius"), 0, HUGE_VAL, true, "> 0")) radius = *v;
        // An exact sphere, or with `segments` the tessellated one (kept for comparisons).
        if (auto* n = r.take("segments")) {
          if (auto v = integer(*n, r.key_path("segments"), 3, 4096, "in [3, 4096]"))
            mesh = detail::sphere_mesh(radius, static_cast<int>(*v));
        } else {
          mesh = shadows::TriangleMesh{};
          mesh->sphere = shadows::Sphere{{0, 0, 0}, {Vec3{1 / radius, 0, 0}, Vec3{0, 1 / radius, 0}, Vec3{0, 0, 1 / radius}}};
        }
      } else if (o.shape == "mesh") {
        keys.push_back("file");
        const toml::node* file = r.take("file");
        if (!file) {
          m_diag.error(t.source(), "missing key 'file' in [[object]] with shape = \"mesh\"; expected file = \"name.obj\" (OBJ, PLY, OFF or STL)");
        } else if (!file->is_string()) {
          fail(*file, r.key_path("file"), "a file name (a string)");
        } else {
          try {
            mesh = detail::read_mesh_file(m_base / file->as_string()->get());
            record_input(file->as_string()->get(), input::hash_file(m_base / file->as_string()->get()));
          } catch (const std::exception& e) {
            m_diag.error(file->source(), r.key_path("file") + ": " + e.what());
          }
        }
      } else {
        m_diag.error(shape->source(), r.key_path("shape") + ": unknown shape \"" + o.shape +
                                          "\"; expected " + shapes.substr(8));
      }
    }
    if (auto* n = r.take("albedo"))
      if (auto c = rgb(*n, r.key_path("albedo"))) o.albedo = *c;
    Vec3 translate{}, rotate{}, scale{1, 1, 1};
    if (auto* n = r.take("translate"))
      if (auto v = vec3(*n, r.key_path("translate"))) translate = *v;
    if (auto* n = r.take("rotate"))
      if (auto v = vec3(*n, r.key_path("rotate"))) rotate = *v;
    if (auto* n = r.take("scale")) {
      if (number_of(*n)) {
        if (auto w = number(*n, r.key_path("scale"), 0, HUGE_VAL, true, "> 0")) scale = {*w, *w, *w};
      } else if (auto v = vec3(*n, r.key_path("scale"))) {
        if (v->x != 0 && v->y != 0 && v->z != 0) scale = *v;
        else m_diag.error(n->source(), r.key_path("scale") + ": expected non-zero factors");
      }
    }
    const std::string reason = o.shape.empty() ? std::string("here") : "by shape \"" + o.shape + "\"";
    r.finish(keys, all_keys, reason, "[[object]]");
    if (!mesh) return std::nullopt;
    m_triangles += mesh->triangles.size();
    if (m_triangles > max_scene_triangles) {
      m_diag.error(shape->source(), path + ": expected at most " + std::to_string(max_scene_triangles) +
                                        " triangles in the scene, got " + std::to_string(m_triangles) +
                                        " with this object (" + std::to_string(mesh->triangles.size()) +
                                        " triangles)");
      return std::nullopt;
    }
    transform(*mesh, translate, rotate, scale);
    o.mesh = std::move(*mesh);
    return o;
  }

  // Scale, then rotate about x, y, z (degrees, in that order), then translate.
  static void transform(shadows::TriangleMesh& m, Vec3 t, Vec3 r, Vec3 s) {
    const double k = std::numbers::pi / 180;
    const double cx = std::cos(r.x * k), sx = std::sin(r.x * k);
    const double cy = std::cos(r.y * k), sy = std::sin(r.y * k);
    const double cz = std::cos(r.z * k), sz = std::sin(r.z * k);
    const auto rotate = [&](Vec3 q) {
      q = {q.x, cx * q.y - sx * q.z, sx * q.y + cx * q.z};
      q = {cy * q.x + sy * q.z, q.y, -sy * q.x + cy * q.z};
      return Vec3{cz * q.x - sz * q.y, sz * q.x + cz * q.y, q.z};
    };
    if (m.sphere) {
      // x = R·S·u + t for u with |A₀u| = 1, so A = A₀·S⁻¹·Rᵀ: row i is (A₀)_ii / s_i · R e_i
      // (A₀ = I/radius is diagonal).
      shadows::Sphere& sp = *m.sphere;
      const double a[3] = {sp.to_unit[0].x / s.x, sp.to_unit[1].y / s.y, sp.to_unit[2].z / s.z};
      sp.to_unit = {a[0] * rotate({1, 0, 0}), a[1] * rotate({0, 1, 0}), a[2] * rotate({0, 0, 1})};
      sp.centre = rotate(sp.centre) + t;
    }
    for (Vec3& p : m.positions) p = rotate(Vec3{p.x * s.x, p.y * s.y, p.z * s.z}) + t;
    // A mirroring scale flips the winding; restore outward orientation.
    if (s.x * s.y * s.z < 0)
      for (auto& tri : m.triangles) std::swap(tri[1], tri[2]);
  }
};

}  // namespace

namespace {

// parse_scene, and for a scene file to render (load_scene) the checks that it says something:
// TOML, not empty, with a light. A file not named .toml is named as such in those messages.
Scene parse_scene_text(std::string_view text, const std::string& source_name,
                       const std::filesystem::path& base_dir, bool to_render) {
  Diagnostics diag(text, source_name);
  const bool toml_name = std::filesystem::path(source_name).extension() == ".toml";
  const std::string not_toml_note =
      to_render && !toml_name ? " (" + std::filesystem::path(source_name).filename().string() +
                                    " is not named .toml; haze reads TOML scene files)"
                              : "";
  toml::table root;
  try {
    root = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    if (to_render && !toml_name)
      diag.error(e.source(), "not a TOML file (invalid TOML: " + std::string(e.description()) +
                                 "); expected a TOML scene file (the README's \"Scene files\")");
    else
      diag.error(e.source(), "invalid TOML: " + std::string(e.description()));
    throw SceneError(diag.report());
  }
  SceneParser parser(diag, base_dir);
  Scene scene = parser.parse(root, source_name);
  if (diag.any()) throw SceneError(diag.report());
  if (to_render && (root.empty() || scene.lights.empty())) {
    // Where a [[light]] would go: the line after the last.
    std::uint32_t lines = 0;
    for (char c : text) lines += c == '\n';
    if (!text.empty() && text.back() != '\n') ++lines;
    if (root.empty())
      diag.error(input::SourcePosition{1, 1}, "the scene file is empty; expected a TOML scene with at least one [[light]]" + not_toml_note);
    else
      diag.error(input::SourcePosition{lines + 1, 1}, "the scene has no [[light]]; expected at least one [[light]] table (without a "
                                 "light every pixel is the background)" + not_toml_note);
    throw SceneError(diag.report());
  }
  return scene;
}

}  // namespace

Scene parse_scene(std::string_view text, const std::string& source_name,
                  const std::filesystem::path& base_dir) {
  return parse_scene_text(text, source_name, base_dir, false);
}

Scene load_scene(const std::filesystem::path& file) {
  if (file.extension() == ".gltf" || file.extension() == ".glb") {
    Scene scene = load_gltf(file);
    if (scene.lights.empty())
      throw SceneError(file.string() + ": error: the glTF file has no point or spot light (KHR_lights_punctual); "
                                       "expected at least one (without a light every pixel is the background)");
    return scene;
  }
  std::string text;
  try {
    text = input::read_file_limited(file, max_scene_file_bytes);
  } catch (const std::exception&) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(file, ec) &&
        std::filesystem::file_size(file, ec) > max_scene_file_bytes)
      throw SceneError(file.string() + ": error: the scene file is " +
                       std::to_string(std::filesystem::file_size(file, ec)) + " bytes; expected at most " +
                       std::to_string(max_scene_file_bytes) + " bytes (64 MiB)");
    if (std::filesystem::exists(file, ec) && !std::filesystem::is_regular_file(file, ec))
      throw SceneError(file.string() + ": error: the scene file is not a regular file");
    throw SceneError(file.string() + ": error: cannot open the scene file");
  }
  return parse_scene_text(text, file.string(), file.parent_path(), true);
}

std::vector<shadows::TriangleMesh> scene_meshes(const Scene& scene) {
  std::vector<shadows::TriangleMesh> out;
  out.reserve(scene.objects.size());
  for (const auto& o : scene.objects) out.push_back(o.mesh);
  return out;
}

}  // namespace haze::renderer
