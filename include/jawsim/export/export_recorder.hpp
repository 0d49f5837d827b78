#pragma once
/// \file export_recorder.hpp
/// Collects a run's frames for the export while the run goes: the skin's positions
/// per frame (single precision, what glTF stores), the skull's and mandible's poses,
/// the jaw opening. The run's frame sink (src/run/) forwards to it; it is not step
/// code (it stores a frame's worth per output frame, not per step).
///
/// Extending it (food, when it lands): a body mesh with per-frame poses is a RigidPart
/// with X_WB filled (add_rigid_part), a mesh with per-frame vertices a DeformingMesh
/// (add_deforming_mesh); both go into scene() as they are.

#include "jawsim/export/export_scene.hpp"
#include "jawsim/scene/scene.hpp"

#include <array>

#include <filesystem>
#include <vector>

namespace jawsim {

/// File names in a run folder that `jawsim export` reads besides trace.csv, jaw.csv and
/// skin_initial.obj (written by every run of a scene with a jaw).
inline constexpr const char* kBodiesObj = "bodies.obj";
inline constexpr const char* kBodiesCsv = "bodies.csv";
inline constexpr const char* kBodiesCsvHeader = "t,body,x_m,y_m,z_m,qw,qx,qy,qz\n";
/// Scenes with food: its surface (FoodBody::base_mesh(), at the start) and its nodes per
/// frame while it is in the mouth (no rows for a frame once it is swallowed).
inline constexpr const char* kFoodObj = "food.obj";
inline constexpr const char* kFoodTraceCsv = "food_trace.csv";
inline constexpr const char* kFoodTraceHeader = "t,node,x_m,y_m,z_m\n";
/// The food's colour in the export (linear RGB, a carrot's orange as the renderer's).
inline constexpr std::array<float, 4> kFoodRgba{0.93f, 0.52f, 0.16f, 1.0f};

/// The food as an exported deforming mesh: per frame t_s[k] its surface vertices
/// x_W[k] (empty: not in the mouth any more, hidden, drawn where it was last).
/// Frames before it is first seen hold the rest vertices.
DeformingMesh food_mesh(const std::vector<Vec3>& rest, std::vector<std::array<int, 3>> triangles,
                        const std::vector<std::vector<Vec3>>& x_W);

/// The jaw rig's meshes as exported parts, vertices at X_WB = identity (the mandible
/// and lower teeth moved to the rig's initial pose X_SM(0), as the renderer does), no
/// poses yet: skull and upper_teeth ride the skull, mandible and lower_teeth the
/// mandible; then each object of the scene's eyes (eye_part), riding the skull (only with
/// the jaw rig, whose skull is their frame). Empty for a scene without jaw meshes.
std::vector<RigidPart> rig_parts(const Scene& scene);

/// An eye part (an object of `skin.face.eyes`, fixed in the skull) as exported: group
/// eyes, colour by name as the renderer's (eye_colours.hpp: pupil, iris, caruncle, else sclera),
/// roughness 0.15 (a wet surface that catches the viewer's light).
RigidPart eye_part(const std::string& name, std::vector<Vec3> p_B,
                   std::vector<std::array<int, 3>> triangles);

/// Whether a rig part's name is an eye part's (it contains "eye").
bool is_eye_part(const std::string& part_name);

/// The body ("skull" or "mandible") a rig part rides, from its name.
BodyId rig_part_body(const std::string& part_name);

class ExportRecorder {
 public:
  /// keep_skin: store the skin's positions per frame (needed for the glTF; off when
  /// the run only writes bodies.csv).
  ExportRecorder(const Scene& scene, bool keep_skin);

  void add_bodies(double t_s, const Iso3& X_WS, const Iso3& X_WM);
  void add_skin(double t_s, const Eigen::VectorXd& x_W);
  void add_jaw(double t_s, double opening_rad);
  /// The food at a frame: surface_W in base's vertex order, empty once swallowed; the
  /// first call keeps base (the food's surface mesh). Frames as add_bodies.
  void add_food(const std::vector<Vec3>& surface_W, const TriangleMesh& base);
  /// food.obj and food_trace.csv (full precision) for `jawsim export DIR`; nothing
  /// without food.
  void write_food_files(const std::filesystem::path& dir) const;

  void add_rigid_part(RigidPart part) { extra_rigid_.push_back(std::move(part)); }
  void add_deforming_mesh(DeformingMesh mesh) { extra_deforming_.push_back(std::move(mesh)); }

  /// bodies.obj (the rig parts at X_WB = identity, one `o` object per part) and
  /// bodies.csv (t,body,x_m,y_m,z_m,qw,qx,qy,qz: skull and mandible X_WB per frame,
  /// full precision). Nothing for a scene without jaw meshes.
  void write_body_files(const std::filesystem::path& dir) const;

  /// What was recorded, over the frames every source reached (a diverged run may have
  /// poses for one frame more than skin positions).
  ExportScene scene() const;

 private:
  std::string title_;
  bool keep_skin_;
  std::vector<std::array<int, 3>> skin_triangles_;
  std::vector<float> skin_lip_field_;  ///< empty when the face has no lips
  bool has_skin_ = false;
  std::vector<RigidPart> parts_;
  std::vector<double> body_t_s_, skin_t_s_;
  std::vector<Iso3> X_WS_, X_WM_;
  std::vector<Eigen::VectorXf> skin_x_W_;
  std::vector<JawCurvePoint> jaw_;
  TriangleMesh food_base_;
  std::vector<std::vector<Vec3>> food_x_W_;  // per frame, empty when swallowed
  std::vector<RigidPart> extra_rigid_;
  std::vector<DeformingMesh> extra_deforming_;
};

}  // namespace jawsim
