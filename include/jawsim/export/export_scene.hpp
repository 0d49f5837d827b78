#pragma once
/// \file export_scene.hpp
/// What an exported animation holds, independent of where it came from (a run in
/// progress, export_recorder.hpp, or an earlier run's folder, run_folder.hpp) and of
/// the file format (gltf_writer.hpp): frame times, meshes whose vertices move per frame
/// (the outer skin; food that deforms), rigid parts on bodies whose poses move per frame
/// (skull, mandible, teeth; food pieces), and the jaw's opening curve for the viewer.
///
/// Frames: metres, the head frame (+Y up, +Z forward out of the face, +X to the
/// subject's left), which is glTF's frame as it is.

#include "jawsim/face/lip_field.hpp"
#include "jawsim/lattice/body.hpp"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace jawsim {

/// The viewer's toggles act on groups: a part belongs to one.
enum class ExportGroup { kSkin, kBones, kTeeth, kEyes, kOther };
const char* export_group_name(ExportGroup group);

/// A mesh whose vertices move per frame (the outer skin layer).
struct DeformingMesh {
  std::string name;
  ExportGroup group = ExportGroup::kSkin;
  std::array<float, 4> rgba{0.9f, 0.72f, 0.62f, 1.0f};  ///< linear base colour, alpha
  /// Empty: the vertices are exported as points (an inline lattice has no faces).
  std::vector<std::array<int, 3>> triangles;
  /// Per frame: x_W of every vertex (3 n values: x0, y0, z0, x1, ...), m. Single
  /// precision is what glTF stores; a 20 cm face then keeps 0.02 um.
  std::vector<Eigen::VectorXf> x_W;
  /// Per frame: whether the mesh is shown (food once swallowed is not); empty: always.
  /// A hidden frame keeps some finite positions (the exporters hold the last shown
  /// ones) and the glTF scales the mesh's node to zero there (a STEP channel).
  std::vector<char> visible;
  /// Optional lip field per vertex (face/lip_field.hpp), written as the vertex attribute
  /// _LIP_FIELD with lip_rgb in the mesh's extras: the viewer page blends lip_rgb in per
  /// fragment where the field is below 1, as the offscreen renderer does. Empty: none.
  std::vector<float> lip_field;
  std::array<float, 3> lip_rgb = kLipRgb;
};

/// A rigid mesh fixed in a body: vertices in the body frame at X_WB = identity (the
/// BodyMotion convention: every body frame is the world frame at t = 0).
struct RigidPart {
  std::string name;
  ExportGroup group = ExportGroup::kBones;
  std::array<float, 4> rgba{0.85f, 0.82f, 0.72f, 1.0f};
  /// glTF metallic-roughness roughness, [0, 1]: 0.7 for bone, lower for wet parts (eyes).
  float roughness = 0.7f;
  std::vector<Vec3> p_B;  ///< vertices in the body frame, m
  std::vector<std::array<int, 3>> triangles;
  /// X_WB per frame; empty: the part does not move (identity throughout).
  std::vector<Iso3> X_WB;
};

/// One point of the jaw's opening curve (jaw.csv's rot_x_rad).
struct JawCurvePoint {
  double t_s = 0.0;
  double opening_rad = 0.0;
};

struct ExportScene {
  std::string title;        ///< shown by the viewer (the scene's name or file)
  std::vector<double> t_s;  ///< frame times k / fps, s, increasing
  std::vector<DeformingMesh> deforming;
  std::vector<RigidPart> rigid;
  std::vector<JawCurvePoint> jaw;  ///< empty without a jaw

  int frame_count() const { return static_cast<int>(t_s.size()); }
};

/// Throws std::invalid_argument naming what is inconsistent: no frame, times not
/// increasing, a mesh with a frame count or vertex count that differs from the rest,
/// a triangle index out of range, a non-finite position or pose.
void check_export_scene(const ExportScene& scene);

}  // namespace jawsim
