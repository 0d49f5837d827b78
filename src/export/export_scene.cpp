#include "jawsim/export/export_scene.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace jawsim {

const char* export_group_name(ExportGroup group) {
  switch (group) {
    case ExportGroup::kSkin: return "skin";
    case ExportGroup::kBones: return "bones";
    case ExportGroup::kTeeth: return "teeth";
    case ExportGroup::kEyes: return "eyes";
    case ExportGroup::kOther: break;
  }
  return "other";
}

namespace {

void fail(const std::string& what) {
  throw std::invalid_argument("export: " + what);
}

void check_triangles(const std::string& name, const std::vector<std::array<int, 3>>& tris,
                     int vertex_count) {
  if (tris.empty()) fail(name + ": no triangle");
  for (const auto& t : tris)
    for (int i : t)
      if (i < 0 || i >= vertex_count)
        fail(name + ": triangle index " + std::to_string(i) + " out of range (" +
             std::to_string(vertex_count) + " vertices)");
}

void check_deforming(const DeformingMesh& m, int frames) {
  if (static_cast<int>(m.x_W.size()) != frames)
    fail(m.name + ": " + std::to_string(m.x_W.size()) + " frames of positions, expected " +
         std::to_string(frames));
  const Eigen::Index n3 = m.x_W.front().size();
  if (n3 == 0 || n3 % 3 != 0) fail(m.name + ": position count not a positive multiple of 3");
  for (const Eigen::VectorXf& x : m.x_W) {
    if (x.size() != n3) fail(m.name + ": the vertex count changes between frames");
    if (!x.allFinite()) fail(m.name + ": a position is not finite");
  }
  if (!m.triangles.empty()) check_triangles(m.name, m.triangles, static_cast<int>(n3 / 3));
  if (!m.visible.empty() && static_cast<int>(m.visible.size()) != frames)
    fail(m.name + ": " + std::to_string(m.visible.size()) + " visibility flags, expected " +
         std::to_string(frames));
  if (!m.lip_field.empty() && static_cast<Eigen::Index>(m.lip_field.size()) * 3 != n3)
    fail(m.name + ": " + std::to_string(m.lip_field.size()) + " lip field values, expected " +
         std::to_string(n3 / 3));
  for (float q : m.lip_field)
    if (!std::isfinite(q)) fail(m.name + ": a lip field value is not finite");
}

void check_rigid(const RigidPart& p, int frames) {
  if (!p.X_WB.empty() && static_cast<int>(p.X_WB.size()) != frames)
    fail(p.name + ": " + std::to_string(p.X_WB.size()) + " poses, expected " +
         std::to_string(frames));
  for (const Iso3& X : p.X_WB)
    if (!X.matrix().allFinite()) fail(p.name + ": a pose is not finite");
  for (const Vec3& v : p.p_B)
    if (!v.allFinite()) fail(p.name + ": a vertex is not finite");
  check_triangles(p.name, p.triangles, static_cast<int>(p.p_B.size()));
}

}  // namespace

void check_export_scene(const ExportScene& scene) {
  if (scene.t_s.empty()) fail("no frame");
  for (size_t k = 1; k < scene.t_s.size(); ++k)
    if (!(static_cast<float>(scene.t_s[k]) > static_cast<float>(scene.t_s[k - 1])))
      fail("frame times do not increase at frame " + std::to_string(k));
  if (scene.deforming.empty() && scene.rigid.empty()) fail("nothing to export (no mesh)");
  for (const DeformingMesh& m : scene.deforming) check_deforming(m, scene.frame_count());
  for (const RigidPart& p : scene.rigid) check_rigid(p, scene.frame_count());
}

}  // namespace jawsim
