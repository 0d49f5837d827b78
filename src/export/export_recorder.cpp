#include "jawsim/export/export_recorder.hpp"

#include "jawsim/base/g17.hpp"
#include "jawsim/base/output_file.hpp"
#include "jawsim/face/eye_colours.hpp"
#include "jawsim/face/lip_field.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <stdexcept>

namespace jawsim {

namespace fs = std::filesystem;

namespace {

// Colours (linear RGB) close to the offscreen renderer's.
constexpr std::array<float, 4> kBoneRgba{0.86f, 0.82f, 0.70f, 1.0f};
constexpr std::array<float, 4> kTeethRgba{0.97f, 0.96f, 0.90f, 1.0f};

/// The pieces of one rig part as one mesh.
RigidPart merged_part(const std::string& name, ExportGroup group,
                      const std::vector<TriangleMesh>& pieces, const Iso3& X) {
  RigidPart part;
  part.name = name;
  part.group = group;
  part.rgba = group == ExportGroup::kTeeth ? kTeethRgba : kBoneRgba;
  for (const TriangleMesh& m : pieces) {
    const int base = static_cast<int>(part.p_B.size());
    for (const Vec3& p : m.vertices) part.p_B.push_back(X * p);
    for (const auto& t : m.triangles)
      part.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  return part;
}

void add_eye_parts(const Scene& scene, std::vector<RigidPart>& parts) {
  for (const TriangleMesh& m : scene.eyes) {
    const std::string name = is_eye_part(m.name) ? m.name : "eye_" + m.name;
    parts.push_back(eye_part(name, m.vertices, m.triangles));
  }
}

}  // namespace

bool is_eye_part(const std::string& part_name) {
  return part_name.find("eye") != std::string::npos;
}

RigidPart eye_part(const std::string& name, std::vector<Vec3> p_B,
                   std::vector<std::array<int, 3>> triangles) {
  RigidPart part;
  part.name = name;
  part.group = ExportGroup::kEyes;
  const std::array<float, 3> rgb = eye_part_rgb(eye_part_of(name));
  part.rgba = {rgb[0], rgb[1], rgb[2], 1.0f};
  part.roughness = 0.15f;
  part.p_B = std::move(p_B);
  part.triangles = std::move(triangles);
  return part;
}

std::vector<RigidPart> rig_parts(const Scene& scene) {
  std::vector<RigidPart> parts;
  if (!scene.jaw || !scene.jaw->geometry) return parts;
  const JawGeometry& g = *scene.jaw->geometry;
  // The mandible's files hold it closed (frame M); the BodyMotion pose is
  // X_WB(t) = X_SM(t) X_SM(0)^-1, so its vertices go to X_SM(0) once here.
  const Iso3 X_SM0 = scene.jaw->initial_mandible_pose();
  const std::pair<const char*, const std::vector<TriangleMesh>*> skull_side[] = {
      {"skull", &g.skull}, {"upper_teeth", &g.upper_teeth}};
  const std::pair<const char*, const std::vector<TriangleMesh>*> mandible_side[] = {
      {"mandible", &g.mandible}, {"lower_teeth", &g.lower_teeth}};
  for (const auto& [name, pieces] : skull_side)
    if (!pieces->empty())
      parts.push_back(merged_part(
          name, name == std::string("skull") ? ExportGroup::kBones : ExportGroup::kTeeth, *pieces,
          Iso3::Identity()));
  for (const auto& [name, pieces] : mandible_side)
    if (!pieces->empty())
      parts.push_back(merged_part(
          name, name == std::string("mandible") ? ExportGroup::kBones : ExportGroup::kTeeth,
          *pieces, X_SM0));
  add_eye_parts(scene, parts);
  return parts;
}

BodyId rig_part_body(const std::string& part_name) {
  return part_name == "mandible" || part_name == "lower_teeth" ? BodyId::kMandible : BodyId::kSkull;
}

ExportRecorder::ExportRecorder(const Scene& scene, bool keep_skin)
    : title_(scene.name.empty() ? scene.file : scene.name),
      keep_skin_(keep_skin && scene.has_skin()),
      parts_(rig_parts(scene)) {
  if (scene.face) {
    skin_triangles_ = scene.face->triangles;
    skin_lip_field_ = lip_field_if_any(scene.face->initial.x_W, skin_triangles_);
  }
  has_skin_ = scene.has_skin();
}

void ExportRecorder::add_bodies(double t_s, const Iso3& X_WS, const Iso3& X_WM) {
  body_t_s_.push_back(t_s);
  X_WS_.push_back(X_WS);
  X_WM_.push_back(X_WM);
}

void ExportRecorder::add_skin(double t_s, const Eigen::VectorXd& x_W) {
  if (!keep_skin_) return;
  skin_t_s_.push_back(t_s);
  skin_x_W_.push_back(x_W.cast<float>());
}

void ExportRecorder::add_jaw(double t_s, double opening_rad) {
  jaw_.push_back({t_s, opening_rad});
}

DeformingMesh food_mesh(const std::vector<Vec3>& rest, std::vector<std::array<int, 3>> triangles,
                        const std::vector<std::vector<Vec3>>& x_W) {
  DeformingMesh m;
  m.name = "food";
  m.group = ExportGroup::kOther;
  m.rgba = kFoodRgba;
  m.triangles = std::move(triangles);
  const std::vector<Vec3>* shown = &rest;  // the positions a hidden frame keeps
  for (const std::vector<Vec3>& x : x_W) {
    const bool in_mouth = x.size() == rest.size();
    if (in_mouth) shown = &x;
    Eigen::VectorXf f(3 * shown->size());
    for (size_t i = 0; i < shown->size(); ++i) f.segment<3>(3 * i) = (*shown)[i].cast<float>();
    m.x_W.push_back(std::move(f));
    m.visible.push_back(in_mouth ? 1 : 0);
  }
  return m;
}

void ExportRecorder::add_food(const std::vector<Vec3>& surface_W, const TriangleMesh& base) {
  if (food_base_.vertices.empty()) food_base_ = base;
  food_x_W_.push_back(surface_W);
}

void ExportRecorder::write_food_files(const fs::path& dir) const {
  if (food_base_.vertices.empty()) return;
  OutputFile obj(dir / kFoodObj);
  obj.write("# jawsim food surface at the start (m, head frame); food_trace.csv moves it\n");
  obj.write("o food\n");
  for (const Vec3& v : food_base_.vertices) obj.print("v %.17g %.17g %.17g\n", v.x(), v.y(), v.z());
  for (const auto& t : food_base_.triangles)
    obj.print("f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
  obj.close();
  OutputFile csv(dir / kFoodTraceCsv);
  csv.write(kFoodTraceHeader);
  for (size_t k = 0; k < food_x_W_.size() && k < body_t_s_.size(); ++k) {
    for (size_t i = 0; i < food_x_W_[k].size(); ++i) {
      const Vec3& p = food_x_W_[k][i];
      csv.print("%.17g,%zu,%.17g,%.17g,%.17g\n", body_t_s_[k], i, p.x(), p.y(), p.z());
    }
  }
  csv.close();
}

void ExportRecorder::write_body_files(const fs::path& dir) const {
  if (parts_.empty()) return;
  OutputFile obj(dir / kBodiesObj);
  obj.write(
      "# jawsim rig parts at X_WB = identity (m, head frame); skull and upper_teeth ride "
      "the skull, mandible and lower_teeth the mandible (bodies.csv)\n");
  // Formatted into one buffer by append_g17 (the bytes of "%.17g", a fifth of the cost).
  std::string text;
  int base = 1;
  for (const RigidPart& p : parts_) {
    text.reserve(text.size() + p.p_B.size() * (4 + 3 * kG17MaxChars) + p.triangles.size() * 24);
    text += "o " + p.name + "\n";
    for (const Vec3& v : p.p_B) {
      text += 'v';
      for (int i = 0; i < 3; ++i) {
        text += ' ';
        append_g17(text, v[i]);
      }
      text += '\n';
    }
    for (const auto& t : p.triangles) {
      text += 'f';
      for (int i = 0; i < 3; ++i) {
        text += ' ';
        append_int(text, t[static_cast<std::size_t>(i)] + base);
      }
      text += '\n';
    }
    base += static_cast<int>(p.p_B.size());
  }
  obj.write(text);
  obj.close();
  OutputFile csv(dir / kBodiesCsv);
  csv.write(kBodiesCsvHeader);
  for (size_t k = 0; k < body_t_s_.size(); ++k) {
    const std::pair<const char*, const Iso3*> bodies[] = {{"skull", &X_WS_[k]},
                                                          {"mandible", &X_WM_[k]}};
    for (const auto& [name, X] : bodies) {
      const Eigen::Quaterniond q(X->rotation());
      const Vec3 p = X->translation();
      csv.print("%.17g,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", body_t_s_[k], name, p.x(),
                p.y(), p.z(), q.w(), q.x(), q.y(), q.z());
    }
  }
  csv.close();
}

ExportScene ExportRecorder::scene() const {
  ExportScene s;
  s.title = title_;
  size_t frames = has_skin_ && keep_skin_ ? skin_t_s_.size() : body_t_s_.size();
  if (!parts_.empty()) frames = std::min(frames, body_t_s_.size());
  const std::vector<double>& times = has_skin_ && keep_skin_ ? skin_t_s_ : body_t_s_;
  s.t_s.assign(times.begin(), times.begin() + static_cast<long>(frames));
  if (keep_skin_) {
    DeformingMesh skin;
    skin.name = "skin";
    skin.triangles = skin_triangles_;
    skin.lip_field = skin_lip_field_;
    skin.x_W.assign(skin_x_W_.begin(), skin_x_W_.begin() + static_cast<long>(frames));
    s.deforming.push_back(std::move(skin));
  }
  for (RigidPart p : parts_) {
    const std::vector<Iso3>& X = rig_part_body(p.name) == BodyId::kMandible ? X_WM_ : X_WS_;
    p.X_WB.assign(X.begin(), X.begin() + static_cast<long>(frames));
    s.rigid.push_back(std::move(p));
  }
  if (!food_base_.vertices.empty() && food_x_W_.size() >= frames) {
    const std::vector<std::vector<Vec3>> x(food_x_W_.begin(),
                                           food_x_W_.begin() + static_cast<long>(frames));
    s.deforming.push_back(food_mesh(food_base_.vertices, food_base_.triangles, x));
  }
  for (const DeformingMesh& m : extra_deforming_) s.deforming.push_back(m);
  for (const RigidPart& p : extra_rigid_) s.rigid.push_back(p);
  for (const JawCurvePoint& j : jaw_)
    if (s.jaw.size() < frames) s.jaw.push_back(j);
  return s;
}

}  // namespace jawsim
