// glTF 2.0 import (.gltf, .glb) through TinyGLTF (the one translation unit that includes it):
// meshes with their node transforms, the perspective camera, KHR_lights_punctual point and spot
// lights, baseColorFactor as the Lambertian albedo. Everything else is reported once by name.
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <set>

#include "haze/input/files.hpp"
#include "haze/renderer/scene.hpp"

namespace haze::renderer {

namespace {

namespace tg = tinygltf;

// Column-major 4×4 (glTF's layout).
struct Mat4 {
  double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  Mat4 operator*(const Mat4& b) const {
    Mat4 r;
    for (int c = 0; c < 4; ++c)
      for (int row = 0; row < 4; ++row) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += m[k * 4 + row] * b.m[c * 4 + k];
        r.m[c * 4 + row] = s;
      }
    return r;
  }
  Vec3 point(Vec3 p) const {
    return {m[0] * p.x + m[4] * p.y + m[8] * p.z + m[12], m[1] * p.x + m[5] * p.y + m[9] * p.z + m[13],
            m[2] * p.x + m[6] * p.y + m[10] * p.z + m[14]};
  }
  Vec3 vector(Vec3 v) const {
    return {m[0] * v.x + m[4] * v.y + m[8] * v.z, m[1] * v.x + m[5] * v.y + m[9] * v.z,
            m[2] * v.x + m[6] * v.y + m[10] * v.z};
  }
  double det3() const {
    return m[0] * (m[5] * m[10] - m[9] * m[6]) - m[4] * (m[1] * m[10] - m[9] * m[2]) +
           m[8] * (m[1] * m[6] - m[5] * m[2]);
  }
};

// A node's local transform: its matrix, or T·R·S.
Mat4 local_transform(const tg::Node& n) {
  Mat4 out;
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) out.m[i] = n.matrix[i];
    return out;
  }
  Mat4 t, r, s;
  if (n.translation.size() == 3) t.m[12] = n.translation[0], t.m[13] = n.translation[1], t.m[14] = n.translation[2];
  if (n.scale.size() == 3) s.m[0] = n.scale[0], s.m[5] = n.scale[1], s.m[10] = n.scale[2];
  if (n.rotation.size() == 4) {
    // Unit quaternion (x, y, z, w) to a rotation matrix.
    double x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (len > 0) x /= len, y /= len, z /= len, w /= len;
    r.m[0] = 1 - 2 * (y * y + z * z), r.m[1] = 2 * (x * y + z * w), r.m[2] = 2 * (x * z - y * w);
    r.m[4] = 2 * (x * y - z * w), r.m[5] = 1 - 2 * (x * x + z * z), r.m[6] = 2 * (y * z + x * w);
    r.m[8] = 2 * (x * z + y * w), r.m[9] = 2 * (y * z - x * w), r.m[10] = 1 - 2 * (x * x + y * y);
  }
  return t * r * s;
}

class Importer {
 public:
  Importer(const std::filesystem::path& file, const tg::Model& model, Scene& scene, GltfImport& report)
      : m_file(file.string()), m_model(model), m_scene(scene), m_report(report) {}

  void run() {
    note_ignored();
    std::vector<int> roots;
    if (!m_model.scenes.empty()) {
      const int s = m_model.defaultScene >= 0 ? m_model.defaultScene : 0;
      if (s >= static_cast<int>(m_model.scenes.size()))
        fail("/scene", "expected a scene index below " + std::to_string(m_model.scenes.size()) + ", got " +
                           std::to_string(s));
      roots = m_model.scenes[s].nodes;
      m_roots_pointer = "/scenes/" + std::to_string(s) + "/nodes";
    } else {
      // No scene: every node that is nobody's child.
      std::vector<bool> child(m_model.nodes.size());
      for (const auto& n : m_model.nodes)
        for (int c : n.children)
          if (c >= 0 && c < static_cast<int>(child.size())) child[c] = true;
      for (std::size_t i = 0; i < child.size(); ++i)
        if (!child[i]) roots.push_back(static_cast<int>(i));
      m_roots_pointer = "/nodes";
    }
    for (std::size_t i = 0; i < roots.size(); ++i)
      visit(roots[i], Mat4{}, m_roots_pointer + "/" + std::to_string(i), 0);
  }

 private:
  std::string m_file;
  const tg::Model& m_model;
  Scene& m_scene;
  GltfImport& m_report;
  std::string m_roots_pointer;
  bool m_have_camera = false;

  [[noreturn]] void fail(const std::string& pointer, const std::string& message) const {
    throw SceneError(m_file + ": error: " + pointer + ": " + message);
  }

  void ignore(const std::string& what) { m_report.ignored.insert(what); }

  void note_ignored() {
    if (!m_model.animations.empty()) ignore("animations");
    if (!m_model.skins.empty()) ignore("skins");
    if (!m_model.textures.empty()) ignore("textures");
    for (const auto& e : m_model.extensionsUsed)
      if (e != "KHR_lights_punctual") ignore("extension " + e);
    for (const auto& m : m_model.materials) {
      const auto& p = m.pbrMetallicRoughness;
      if (p.metallicFactor != 1 || p.roughnessFactor != 1 || p.metallicRoughnessTexture.index >= 0)
        ignore("metallic-roughness (materials beyond the base colour)");
      if (m.emissiveFactor.size() == 3 && (m.emissiveFactor[0] || m.emissiveFactor[1] || m.emissiveFactor[2]))
        ignore("emission");
      if (m.alphaMode != "OPAQUE" && !m.alphaMode.empty()) ignore("alpha modes");
      if (p.baseColorFactor.size() == 4 && p.baseColorFactor[3] != 1) ignore("base colour alpha");
    }
    for (const auto& l : m_model.lights) {
      if (l.type == "directional") ignore("directional lights");
      if (l.range > 0) ignore("light range");
    }
  }

  template <class T>
  const T& at(const std::vector<T>& v, int i, const std::string& pointer, const char* what) const {
    if (i < 0 || i >= static_cast<int>(v.size()))
      fail(pointer, std::string("expected ") + what + " index below " + std::to_string(v.size()) + ", got " +
                        std::to_string(i));
    return v[i];
  }

  void visit(int index, const Mat4& parent, const std::string& pointer, int depth) {
    if (depth > 64) fail(pointer, "expected a node hierarchy at most 64 deep (is there a cycle?)");
    const tg::Node& node = at(m_model.nodes, index, pointer, "a node");
    const std::string np = "/nodes/" + std::to_string(index);
    if (!node.matrix.empty() && node.matrix.size() != 16)
      fail(np + "/matrix", "expected 16 numbers, got " + std::to_string(node.matrix.size()));
    const Mat4 world = parent * local_transform(node);
    if (!node.weights.empty()) ignore("morph targets");
    if (node.mesh >= 0) mesh(node, world, np);
    if (node.camera >= 0) camera(node, world, np);
    const auto ext = node.extensions.find("KHR_lights_punctual");
    if (ext != node.extensions.end()) light(ext->second, world, np + "/extensions/KHR_lights_punctual");
    for (std::size_t c = 0; c < node.children.size(); ++c)
      visit(node.children[c], world, np + "/children/" + std::to_string(c), depth + 1);
  }

  // The bytes of an accessor's elements: (data, stride, count), checked against its buffer.
  struct View {
    const unsigned char* data = nullptr;
    std::size_t stride = 0, count = 0;
  };
  View view(int index, const std::string& pointer, int component, int type, std::size_t element) const {
    const tg::Accessor& a = at(m_model.accessors, index, pointer, "an accessor");
    const std::string ap = "/accessors/" + std::to_string(index);
    if (a.sparse.isSparse) fail(ap + "/sparse", "expected a dense accessor (sparse accessors are not read)");
    if (a.componentType != component || a.type != type) fail(ap, "expected " + describe(component, type) +
                                                                    ", got componentType " +
                                                                    std::to_string(a.componentType) + " type " +
                                                                    std::to_string(a.type));
    const tg::BufferView& bv = at(m_model.bufferViews, a.bufferView, ap + "/bufferView", "a buffer view");
    const std::string bp = "/bufferViews/" + std::to_string(a.bufferView);
    const tg::Buffer& buf = at(m_model.buffers, bv.buffer, bp + "/buffer", "a buffer");
    const std::size_t stride = bv.byteStride ? bv.byteStride : element;
    if (bv.byteOffset + bv.byteLength > buf.data.size() || bv.byteLength < a.byteOffset ||
        (a.count > 0 && (bv.byteLength - a.byteOffset) / stride < a.count - 1) ||
        (a.count > 0 && a.byteOffset + stride * (a.count - 1) + element > bv.byteLength))
      fail(ap, "expected " + std::to_string(a.count) + " elements inside buffer view " +
                   std::to_string(a.bufferView) + " (" + std::to_string(bv.byteLength) + " bytes) and buffer " +
                   std::to_string(bv.buffer) + " (" + std::to_string(buf.data.size()) + " bytes)");
    return {buf.data.data() + bv.byteOffset + a.byteOffset, stride, a.count};
  }
  static std::string describe(int component, int type) {
    const char* t = type == TINYGLTF_TYPE_VEC3 ? "VEC3" : "SCALAR";
    return std::string("a ") + (component == TINYGLTF_COMPONENT_TYPE_FLOAT ? "float " : "unsigned integer ") + t +
           " accessor";
  }

  void mesh(const tg::Node& node, const Mat4& world, const std::string& np) {
    const tg::Mesh& m = at(m_model.meshes, node.mesh, np + "/mesh", "a mesh");
    const std::string mp = "/meshes/" + std::to_string(node.mesh);
    const bool flip = world.det3() < 0;  // a mirroring transform flips the winding
    for (std::size_t pi = 0; pi < m.primitives.size(); ++pi) {
      const tg::Primitive& p = m.primitives[pi];
      const std::string pp = mp + "/primitives/" + std::to_string(pi);
      if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES) {
        ignore("primitives other than triangles (points, lines, strips, fans)");
        continue;
      }
      if (!p.targets.empty()) ignore("morph targets");
      const auto pos = p.attributes.find("POSITION");
      if (pos == p.attributes.end()) fail(pp + "/attributes", "expected a POSITION attribute");
      for (const auto& [name, accessor] : p.attributes)
        if (name != "POSITION") ignore("vertex attribute " + name.substr(0, name.find('_')));
      Object o;
      o.shape = "mesh";
      const View v = view(pos->second, pp + "/attributes/POSITION", TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3,
                          12);
      for (std::size_t i = 0; i < v.count; ++i) {
        float f[3];
        std::memcpy(f, v.data + i * v.stride, sizeof f);
        if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(f[2]))
          fail("/accessors/" + std::to_string(pos->second), "expected finite positions, got a NaN or infinity at element " +
                                                                 std::to_string(i));
        o.mesh.positions.push_back(world.point({f[0], f[1], f[2]}));
      }
      std::vector<std::uint32_t> idx;
      if (p.indices >= 0) {
        const tg::Accessor& a = at(m_model.accessors, p.indices, pp + "/indices", "an accessor");
        const int c = a.componentType;
        const std::size_t size = c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
                                 : c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
                                 : c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                               : 0;
        if (size == 0)
          fail("/accessors/" + std::to_string(p.indices), "expected unsigned byte, short or int indices, got componentType " +
                                                             std::to_string(c));
        const View iv = view(p.indices, pp + "/indices", c, TINYGLTF_TYPE_SCALAR, size);
        for (std::size_t i = 0; i < iv.count; ++i) {
          std::uint32_t x = 0;
          if (size == 1) x = iv.data[i * iv.stride];
          else if (size == 2) { std::uint16_t s; std::memcpy(&s, iv.data + i * iv.stride, 2); x = s; }
          else std::memcpy(&x, iv.data + i * iv.stride, 4);
          if (x >= v.count)
            fail("/accessors/" + std::to_string(p.indices), "expected vertex indices below " + std::to_string(v.count) +
                                                               ", got " + std::to_string(x) + " at element " +
                                                               std::to_string(i));
          idx.push_back(x);
        }
      } else {
        for (std::size_t i = 0; i < v.count; ++i) idx.push_back(static_cast<std::uint32_t>(i));
      }
      if (idx.size() % 3 != 0) fail(pp, "expected a multiple of 3 vertices for triangles, got " + std::to_string(idx.size()));
      for (std::size_t i = 0; i + 2 < idx.size(); i += 3)
        o.mesh.triangles.push_back(flip ? std::array{idx[i], idx[i + 2], idx[i + 1]} : std::array{idx[i], idx[i + 1], idx[i + 2]});
      m_report.triangles += o.mesh.triangles.size();
      if (m_report.triangles > max_scene_triangles)
        fail(pp, "expected at most " + std::to_string(max_scene_triangles) + " triangles in the scene, got " +
                     std::to_string(m_report.triangles));
      if (p.material >= 0) {
        const tg::Material& mat = at(m_model.materials, p.material, pp + "/material", "a material");
        const auto& b = mat.pbrMetallicRoughness.baseColorFactor;
        if (b.size() >= 3) o.albedo = {b[0], b[1], b[2]};
        for (double& a : o.albedo)
          if (!(a >= 0 && a <= 1))
            fail("/materials/" + std::to_string(p.material) + "/pbrMetallicRoughness/baseColorFactor",
                 "expected components in [0, 1]");
        if (mat.pbrMetallicRoughness.baseColorTexture.index >= 0) ignore("textures");
      } else {
        o.albedo = {1, 1, 1};  // glTF's default material: base colour 1
      }
      m_scene.objects.push_back(std::move(o));
    }
  }

  void camera(const tg::Node& node, const Mat4& world, const std::string& np) {
    const tg::Camera& c = at(m_model.cameras, node.camera, np + "/camera", "a camera");
    const std::string cp = "/cameras/" + std::to_string(node.camera);
    if (m_have_camera) {
      ignore("cameras after the first");
      return;
    }
    if (c.type != "perspective") {
      ignore("orthographic cameras");
      return;
    }
    const double yfov = c.perspective.yfov * 180 / std::numbers::pi;
    if (!(yfov > 0 && yfov < 180)) fail(cp + "/perspective/yfov", "expected an angle in (0, π) radians");
    m_have_camera = true;
    Camera& cam = m_scene.camera;
    cam.position = world.point({0, 0, 0});
    const Vec3 forward = world.vector({0, 0, -1}), up = world.vector({0, 1, 0});
    if (!(length(forward) > 0) || !(length(cross(forward, up)) > 0)) fail(np, "expected an invertible camera transform");
    cam.look_at = cam.position + normalized(forward);
    cam.up = normalized(up);
    cam.vfov = yfov;
    if (c.perspective.aspectRatio > 0) {
      cam.height = 480;
      cam.width = std::clamp(static_cast<int>(std::lround(480 * c.perspective.aspectRatio)), 1,
                             static_cast<int>(max_image_side));
    }
    if (c.perspective.zfar > 0 || c.perspective.znear > 0) ignore("camera clipping planes (znear, zfar)");
  }

  void light(const tg::Value& ext, const Mat4& world, const std::string& pointer) {
    if (!ext.IsObject() || !ext.Has("light") || !ext.Get("light").IsNumber())
      fail(pointer, "expected {\"light\": index}");
    const int index = ext.Get("light").GetNumberAsInt();
    const tg::Light& l = at(m_model.lights, index, pointer + "/light", "a light");
    const std::string lp = "/extensions/KHR_lights_punctual/lights/" + std::to_string(index);
    if (l.type == "directional") return;  // reported as ignored
    if (l.type != "point" && l.type != "spot") fail(lp + "/type", "expected \"point\", \"spot\" or \"directional\", got \"" + l.type + "\"");
    PointLight p;
    p.name = l.name;
    p.position = world.point({0, 0, 0});
    const Vec3 axis = world.vector({0, 0, -1});
    if (!(length(axis) > 0)) fail(pointer, "expected an invertible light transform");
    p.axis = normalized(axis);
    // Candela (lm/sr) to W/sr at 683 lm/W, as haze fit converts (fit/distribution_file.hpp).
    Rgb colour{1, 1, 1};
    if (l.color.size() == 3) colour = {l.color[0], l.color[1], l.color[2]};
    if (!(l.intensity >= 0) || !std::isfinite(l.intensity)) fail(lp + "/intensity", "expected a finite number ≥ 0");
    for (int c = 0; c < 3; ++c) {
      if (!(colour[c] >= 0 && colour[c] <= 1)) fail(lp + "/color", "expected components in [0, 1]");
      p.intensity[c] = l.intensity * colour[c] / gltf_lumens_per_watt;
    }
    if (l.type == "spot") {
      const double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
      if (!(outer > 0 && outer <= std::numbers::pi / 2))
        fail(lp + "/spot/outerConeAngle", "expected an angle in (0, π/2]");
      if (!(inner >= 0 && inner < outer)) fail(lp + "/spot/innerConeAngle", "expected an angle in [0, outerConeAngle)");
      p.distribution = gltf_spot(inner, outer);
      p.distribution_name = "gltf spot " + std::to_string(inner) + " " + std::to_string(outer);
    } else {
      p.distribution_name = "isotropic";
    }
    m_scene.lights.push_back(std::move(p));
  }
};

bool no_images(tg::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

}  // namespace

airlight::PiecewiseCosine gltf_spot(double inner, double outer) {
  // KHR_lights_punctual: scale = 1/max(0.001, cos inner − cos outer), offset = −cos outer·scale,
  // D = clamp(ς·scale + offset, 0, 1)², i.e. ((ς − c_o)/Δ)² on [c_o, c_o + Δ], 1 above, 0 below.
  const double co = std::cos(outer), delta = std::max(0.001, std::cos(inner) - co);
  const double ci = std::min(1.0, co + delta);
  const double k = 1 / (delta * delta);
  std::vector<airlight::CosinePiece> pieces;
  const std::vector<double> ramp = {co * co * k, -2 * co * k, k};
  pieces.push_back({co, ci, airlight::CosinePolynomial::from_power(ramp)});
  if (ci < 1) pieces.push_back({ci, 1, airlight::CosinePolynomial::from_power(std::vector<double>{1})});
  return airlight::PiecewiseCosine::from_pieces(std::move(pieces));
}

void read_gltf(const std::filesystem::path& file, Scene& scene, GltfImport& report) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw SceneError(file.string() + ": error: cannot open the glTF file");
  if (std::filesystem::file_size(file, ec) > max_mesh_file_bytes)
    throw SceneError(file.string() + ": error: the glTF file is larger than " + std::to_string(max_mesh_file_bytes) +
                     " bytes");
  tg::TinyGLTF loader;
  loader.SetImageLoader(no_images, nullptr);
  tg::Model model;
  std::string err, warn;
  const bool binary = file.extension() == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, file.string())
                         : loader.LoadASCIIFromFile(&model, &err, &warn, file.string());
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    throw SceneError(file.string() + ": error: not a readable glTF 2.0 file: " + err);
  }
  // The files it read: itself and its external buffers, by name relative to the file's folder.
  report.files.push_back(file);
  for (const auto& b : model.buffers)
    if (!b.uri.empty() && b.uri.rfind("data:", 0) != 0) report.files.push_back(file.parent_path() / b.uri);
  Importer(file, model, scene, report).run();
}

Scene load_gltf(const std::filesystem::path& file) {
  Scene scene;
  scene.source = file.string();
  GltfImport report;
  read_gltf(file, scene, report);
  for (const auto& f : report.files)
    scene.inputs.push_back({f.lexically_relative(file.parent_path()).string(), input::hash_file(f)});
  scene.notes = report.notes(file.string());
  return scene;
}

std::vector<std::string> GltfImport::notes(const std::string& file) const {
  if (ignored.empty()) return {};
  std::string s = file + ": note: ignored (not modelled by haze): ";
  bool first = true;
  for (const auto& i : ignored) {
    s += (first ? "" : ", ") + i;
    first = false;
  }
  return {s};
}

}  // namespace haze::renderer
