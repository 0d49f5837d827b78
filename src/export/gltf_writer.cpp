#include "jawsim/export/gltf_writer.hpp"

#include "jawsim/face/lip_field.hpp"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

namespace jawsim {

using nlohmann::json;

namespace {

// glTF enums.
constexpr int kFloat = 5126;
constexpr int kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kTriangles = 4;
constexpr int kPoints = 0;

/// The BIN chunk and the JSON arrays that index into it.
class GltfBuilder {
 public:
  /// A FLOAT accessor of `count` elements of `type` ("SCALAR", "VEC3", "VEC4"), with
  /// min and max (required for POSITION and animation inputs, useful everywhere).
  int add_floats(const float* data, size_t count, const char* type, int components,
                 int target = 0) {
    const int view = add_view(data, count * components * sizeof(float), target);
    std::vector<float> lo(components, std::numeric_limits<float>::max());
    std::vector<float> hi(components, std::numeric_limits<float>::lowest());
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < components; ++c) {
        lo[c] = std::min(lo[c], data[i * components + c]);
        hi[c] = std::max(hi[c], data[i * components + c]);
      }
    accessors_.push_back({{"bufferView", view},
                          {"componentType", kFloat},
                          {"count", count},
                          {"type", type},
                          {"min", lo},
                          {"max", hi}});
    return static_cast<int>(accessors_.size()) - 1;
  }

  int add_indices(const std::vector<std::array<int, 3>>& tris) {
    std::vector<std::uint32_t> idx;
    idx.reserve(tris.size() * 3);
    for (const auto& t : tris)
      for (int i : t) idx.push_back(static_cast<std::uint32_t>(i));
    const int view = add_view(idx.data(), idx.size() * sizeof(std::uint32_t), kElementArrayBuffer);
    const auto [lo, hi] = std::minmax_element(idx.begin(), idx.end());
    accessors_.push_back({{"bufferView", view},
                          {"componentType", kUnsignedInt},
                          {"count", idx.size()},
                          {"type", "SCALAR"},
                          {"min", {*lo}},
                          {"max", {*hi}}});
    return static_cast<int>(accessors_.size()) - 1;
  }

  json& doc() { return doc_; }

  std::vector<std::uint8_t> finish() {
    doc_["asset"] = {{"version", "2.0"}, {"generator", "jawsim"}};
    doc_["accessors"] = accessors_;
    doc_["bufferViews"] = views_;
    doc_["buffers"] = json::array({{{"byteLength", bin_.size()}}});
    std::string text = doc_.dump();
    while (text.size() % 4 != 0) text.push_back(' ');  // JSON chunk: padded with spaces
    const std::uint32_t total = static_cast<std::uint32_t>(12 + 8 + text.size() + 8 + bin_.size());
    std::vector<std::uint8_t> out;
    out.reserve(total);
    put_u32(out, 0x46546C67u);  // "glTF"
    put_u32(out, 2u);
    put_u32(out, total);
    put_u32(out, static_cast<std::uint32_t>(text.size()));
    put_u32(out, 0x4E4F534Au);  // "JSON"
    out.insert(out.end(), text.begin(), text.end());
    put_u32(out, static_cast<std::uint32_t>(bin_.size()));
    put_u32(out, 0x004E4942u);  // "BIN\0"
    out.insert(out.end(), bin_.begin(), bin_.end());
    return out;
  }

 private:
  int add_view(const void* data, size_t bytes, int target) {
    const size_t offset = bin_.size();  // kept 4-byte aligned: every element is 4 bytes
    bin_.resize(offset + bytes);
    std::memcpy(bin_.data() + offset, data, bytes);
    json view = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes}};
    if (target != 0) view["target"] = target;
    views_.push_back(view);
    return static_cast<int>(views_.size()) - 1;
  }

  static void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }

  json doc_ = json::object();
  json accessors_ = json::array();
  json views_ = json::array();
  std::vector<std::uint8_t> bin_;
};

int add_material(json& materials, const std::string& name, const std::array<float, 4>& rgba,
                 bool double_sided, float roughness = 0.7f) {
  json m = {{"name", name},
            {"pbrMetallicRoughness",
             {{"baseColorFactor", rgba}, {"metallicFactor", 0.0}, {"roughnessFactor", roughness}}}};
  if (double_sided) m["doubleSided"] = true;
  if (rgba[3] < 1.0f) m["alphaMode"] = "BLEND";
  materials.push_back(m);
  return static_cast<int>(materials.size()) - 1;
}

Eigen::VectorXf flatten(const std::vector<Vec3>& p) {
  Eigen::VectorXf x(3 * p.size());
  for (size_t i = 0; i < p.size(); ++i) x.segment<3>(3 * i) = p[i].cast<float>();
  return x;
}

// The morph targets (frames 1..N-1 as deltas from frame 0) of one deforming mesh.
json morph_targets(GltfBuilder& b, const DeformingMesh& m, const Eigen::VectorXf& n0) {
  json targets = json::array();
  const size_t n = static_cast<size_t>(m.x_W.front().size() / 3);
  for (size_t k = 1; k < m.x_W.size(); ++k) {
    const Eigen::VectorXf dx = m.x_W[k] - m.x_W.front();
    json target = {{"POSITION", b.add_floats(dx.data(), n, "VEC3", 3, kArrayBuffer)}};
    if (!m.triangles.empty()) {
      const Eigen::VectorXf dn = vertex_normals(m.x_W[k], m.triangles) - n0;
      target["NORMAL"] = b.add_floats(dn.data(), n, "VEC3", 3, kArrayBuffer);
    }
    targets.push_back(target);
  }
  return targets;
}

// Key k of the weights channel is one-hot on target k - 1 (frame k), zero at frame 0.
std::vector<float> one_hot_weights(int frames) {
  const int targets = frames - 1;
  std::vector<float> w(static_cast<size_t>(frames) * targets, 0.0f);
  for (int k = 1; k < frames; ++k) w[static_cast<size_t>(k) * targets + (k - 1)] = 1.0f;
  return w;
}

// X_WB per frame as glTF translation and rotation outputs. Successive quaternions are
// kept in one hemisphere so slerp takes the short way.
void pose_outputs(const std::vector<Iso3>& X, std::vector<float>& t, std::vector<float>& r) {
  Eigen::Quaterniond prev = Eigen::Quaterniond::Identity();
  for (const Iso3& x : X) {
    Eigen::Quaterniond q(x.rotation());
    q.normalize();
    if (q.dot(prev) < 0.0) q.coeffs() = -q.coeffs();
    prev = q;
    const Eigen::Vector3d p = x.translation();
    t.insert(t.end(), {float(p.x()), float(p.y()), float(p.z())});
    Eigen::Vector4f qf(float(q.x()), float(q.y()), float(q.z()), float(q.w()));
    qf.normalize();  // unit in single precision (the validator checks)
    r.insert(r.end(), {qf.x(), qf.y(), qf.z(), qf.w()});
  }
}

bool moves(const std::vector<Iso3>& X) {
  for (const Iso3& x : X)
    if (!x.isApprox(Iso3::Identity(), 1e-12)) return true;
  return false;
}

}  // namespace

Eigen::VectorXf vertex_normals(const Eigen::VectorXf& x,
                               const std::vector<std::array<int, 3>>& tris) {
  const Eigen::Index n = x.size() / 3;
  Eigen::MatrixXd acc = Eigen::MatrixXd::Zero(3, n);
  for (const auto& t : tris) {
    const Eigen::Vector3d a = x.segment<3>(3 * t[0]).cast<double>();
    const Eigen::Vector3d e1 = x.segment<3>(3 * t[1]).cast<double>() - a;
    const Eigen::Vector3d e2 = x.segment<3>(3 * t[2]).cast<double>() - a;
    const Eigen::Vector3d area2 = e1.cross(e2);  // twice the area along the normal
    for (int i : t) acc.col(i) += area2;
  }
  Eigen::VectorXf out(3 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double len = acc.col(i).norm();
    const Eigen::Vector3d u =
        len > 0.0 ? Eigen::Vector3d(acc.col(i) / len) : Eigen::Vector3d::UnitY();
    Eigen::Vector3f uf = u.cast<float>();
    uf.normalize();
    out.segment<3>(3 * i) = uf;
  }
  return out;
}

std::vector<std::uint8_t> write_glb(const ExportScene& scene) {
  check_export_scene(scene);
  GltfBuilder b;
  json nodes = json::array(), meshes = json::array(), materials = json::array();
  json samplers = json::array(), channels = json::array();
  const int frames = scene.frame_count();
  std::vector<float> times(scene.t_s.begin(), scene.t_s.end());
  const int input = frames > 1 ? b.add_floats(times.data(), times.size(), "SCALAR", 1) : -1;

  for (const DeformingMesh& m : scene.deforming) {
    const size_t n = static_cast<size_t>(m.x_W.front().size() / 3);
    const bool points = m.triangles.empty();
    const Eigen::VectorXf n0 =
        points ? Eigen::VectorXf() : vertex_normals(m.x_W.front(), m.triangles);
    json prim = {{"attributes",
                  {{"POSITION", b.add_floats(m.x_W.front().data(), n, "VEC3", 3, kArrayBuffer)}}},
                 {"material", add_material(materials, m.name, m.rgba, true)},
                 {"mode", points ? kPoints : kTriangles}};
    if (!points) {
      prim["attributes"]["NORMAL"] = b.add_floats(n0.data(), n, "VEC3", 3, kArrayBuffer);
      prim["indices"] = b.add_indices(m.triangles);
    }
    json mesh = {{"name", m.name}};
    if (!m.lip_field.empty()) {  // an application attribute (glTF 2.0: names start with _)
      prim["attributes"]["_LIP_FIELD"] =
          b.add_floats(m.lip_field.data(), n, "SCALAR", 1, kArrayBuffer);
      mesh["extras"]["lip_rgb"] = m.lip_rgb;
      mesh["extras"]["lip_edges"] = {kLipEdges[0], kLipEdges[1]};
    }
    if (frames > 1) {
      prim["targets"] = morph_targets(b, m, n0);
      json names = json::array();
      for (int k = 1; k < frames; ++k) names.push_back("frame_" + std::to_string(k));
      mesh["extras"]["targetNames"] = names;
      mesh["weights"] = std::vector<float>(frames - 1, 0.0f);
    }
    mesh["primitives"] = json::array({prim});
    meshes.push_back(mesh);
    nodes.push_back({{"name", m.name},
                     {"mesh", meshes.size() - 1},
                     {"extras", {{"group", export_group_name(m.group)}}}});
    if (frames > 1) {
      const std::vector<float> w = one_hot_weights(frames);
      samplers.push_back({{"input", input},
                          {"output", b.add_floats(w.data(), w.size(), "SCALAR", 1)},
                          {"interpolation", "LINEAR"}});
      channels.push_back({{"sampler", samplers.size() - 1},
                          {"target", {{"node", nodes.size() - 1}, {"path", "weights"}}}});
    }
    // Hidden frames (food swallowed): the node's scale steps to zero there and back.
    const bool hides = std::find(m.visible.begin(), m.visible.end(), 0) != m.visible.end();
    if (frames > 1 && hides) {
      std::vector<float> scale;
      for (char v : m.visible) scale.insert(scale.end(), 3, v ? 1.0f : 0.0f);
      samplers.push_back({{"input", input},
                          {"output", b.add_floats(scale.data(), m.visible.size(), "VEC3", 3)},
                          {"interpolation", "STEP"}});
      channels.push_back({{"sampler", samplers.size() - 1},
                          {"target", {{"node", nodes.size() - 1}, {"path", "scale"}}}});
    }
  }

  for (const RigidPart& p : scene.rigid) {
    const Eigen::VectorXf x = flatten(p.p_B);
    const Eigen::VectorXf nrm = vertex_normals(x, p.triangles);
    const size_t n = p.p_B.size();
    json prim = {{"attributes",
                  {{"POSITION", b.add_floats(x.data(), n, "VEC3", 3, kArrayBuffer)},
                   {"NORMAL", b.add_floats(nrm.data(), n, "VEC3", 3, kArrayBuffer)}}},
                 {"indices", b.add_indices(p.triangles)},
                 {"material", add_material(materials, p.name, p.rgba, false, p.roughness)},
                 {"mode", kTriangles}};
    meshes.push_back({{"name", p.name}, {"primitives", json::array({prim})}});
    nodes.push_back({{"name", p.name},
                     {"mesh", meshes.size() - 1},
                     {"extras", {{"group", export_group_name(p.group)}}}});
    if (frames < 2 || !moves(p.X_WB)) continue;
    std::vector<float> t, r;
    pose_outputs(p.X_WB, t, r);
    const int node = static_cast<int>(nodes.size()) - 1;
    samplers.push_back({{"input", input},
                        {"output", b.add_floats(t.data(), frames, "VEC3", 3)},
                        {"interpolation", "LINEAR"}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", "translation"}}}});
    samplers.push_back({{"input", input},
                        {"output", b.add_floats(r.data(), frames, "VEC4", 4)},
                        {"interpolation", "LINEAR"}});
    channels.push_back(
        {{"sampler", samplers.size() - 1}, {"target", {{"node", node}, {"path", "rotation"}}}});
  }

  json& doc = b.doc();
  json roots = json::array();
  for (size_t i = 0; i < nodes.size(); ++i) roots.push_back(i);
  doc["scene"] = 0;
  doc["scenes"] = json::array({{{"name", scene.title}, {"nodes", roots}}});
  doc["nodes"] = nodes;
  doc["meshes"] = meshes;
  doc["materials"] = materials;
  if (!channels.empty())
    doc["animations"] =
        json::array({{{"name", "jawsim"}, {"samplers", samplers}, {"channels", channels}}});
  return b.finish();
}

}  // namespace jawsim
