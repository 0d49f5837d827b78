#pragma once
/// \file face_renderer.hpp
/// Renders the jaw scene's face: skull, mandible, both arches of teeth and the skin, in
/// their own colours (lips coloured on the skin near the mouth slit), from a default
/// front or three-quarter view framed on the skin. Built once per run (GL context and
/// buffers made once); then one call per frame.
///
/// How the runner uses it (a sketch; names from include/jawsim):
/// \code
///   FaceBones bones;
///   bones.skull = load_mesh_objects(assets / "meshes/skull.obj", scene_file, "jaw.skull");
///   bones.mandible = load_mesh_objects(assets / "meshes/mandible.obj", ...);
///   bones.upper_teeth = load_mesh_objects(assets / "meshes/upper_teeth.obj", ...);
///   bones.lower_teeth = load_mesh_objects(assets / "meshes/lower_teeth.obj", ...);
///   FaceRenderOptions opt;               // 480 x 360, front view, opaque skin
///   FaceRenderer face(std::move(bones), skin_geometry(face_skin), opt);
///   int rendered = 0;                    // consecutive numbers: ffmpeg stops at a gap
///   // at every k-th output frame, after the state and the rig are at time t:
///   //   rig.kinematics(t, kin);
///   face.write_frame(state.x_W, kin[int(BodyId::kMandible)].X_WB,
///                    out / "frames" / frame_name(rendered++));
///   // initial_final.png: keep the first frame's Image, render the key frame, then
///   write_png(side_by_side(first, key), out / "initial_final.png");
///   // --video, after the last frame:
///   std::string why;
///   if (!encode_video(out / "frames", fps / k, out / "animation.mp4", &why)) warn(why);
/// \endcode
/// Cost at the default 480 x 360 (default face, 3095 nodes and 5940 triangles, plus
/// about 14 000 bone and tooth triangles, 4x MSAA, llvmpipe on 2 shared cores; test
/// FaceRender.TimePerFrame prints it): about 20 ms per frame with llvmpipe's default
/// threads, 33 ms with LP_NUM_THREADS=1, up to 45 ms while the cores are busy with other
/// work. Most of it is llvmpipe's single-threaded vertex and triangle setup; without
/// MSAA a frame takes about 10 ms. CPU work on our side (normals, buffers) is < 1 ms.

#include "jawsim/face/eye_colours.hpp"
#include "jawsim/face/face_skin.hpp"
#include "jawsim/face/lip_field.hpp"
#include "jawsim/lattice/body.hpp"
#include "jawsim/mesh/triangle_mesh.hpp"
#include "jawsim/render/camera.hpp"
#include "jawsim/render/draw_mesh.hpp"
#include "jawsim/render/image.hpp"
#include "jawsim/render/offscreen_renderer.hpp"

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace jawsim::render {

/// Bone and tooth meshes in their rest pose (jaw closed), head frame, as
/// load_mesh_objects returns them. Any list may be empty.
struct FaceBones {
  std::vector<TriangleMesh> skull;        ///< fixed (skull pose is the identity)
  std::vector<TriangleMesh> upper_teeth;  ///< fixed in the skull
  std::vector<TriangleMesh> mandible;     ///< moves with X_WM
  std::vector<TriangleMesh> lower_teeth;  ///< moves with X_WM
  /// Eyeballs, fixed in the skull; coloured by object name (eye_colour) and drawn glossy
  /// (a wet cornea: a small bright highlight of each light).
  std::vector<TriangleMesh> eyes;
};

/// The outer skin layer at rest and, optionally, the inner layer.
struct FaceSkinGeometry {
  Eigen::VectorXd rest_x_W;                   ///< 3 per node at t = 0 (framing, lips)
  std::vector<std::array<int, 3>> triangles;  ///< outer layer faces
  std::vector<Vec3> inner_W;                  ///< optional: inner points at t = 0
  std::vector<double> mandible_weight;        ///< with inner_W: 0 skull ... 1 mandible
  /// How a blended inner point moves (FaceSkin::blend_path): true along the jaw's arc,
  /// carried by the blend frame of its weight about blend_pivot_S (blend_frames.hpp);
  /// false on the chord (1 - w) p + w X_WM p.
  bool inner_on_arc = true;
  Vec3 blend_pivot_S = Vec3::Zero();  ///< the hinge in the skull frame, m
};

/// The geometry of a built two-layer skin (FaceSkin::initial, triangles, inner layer).
FaceSkinGeometry skin_geometry(const FaceSkin& skin);

struct FaceColours {
  Eigen::Vector3f skin = Eigen::Vector3f(0.90f, 0.72f, 0.61f);
  Eigen::Vector3f lips = Eigen::Vector3f(kLipRgb.data());
  Eigen::Vector3f teeth = Eigen::Vector3f(0.96f, 0.95f, 0.88f);
  Eigen::Vector3f bone = Eigen::Vector3f(0.74f, 0.71f, 0.64f);
  Eigen::Vector3f inner = Eigen::Vector3f(0.62f, 0.24f, 0.26f);  ///< inner layer (muscle)
  Eigen::Vector3f tongue = Eigen::Vector3f(0.70f, 0.33f, 0.35f);
  Eigen::Vector3f sclera = Eigen::Vector3f(eye_part_rgb(EyePart::kSclera).data());
  Eigen::Vector3f iris = Eigen::Vector3f(eye_part_rgb(EyePart::kIris).data());  ///< brown
  Eigen::Vector3f pupil = Eigen::Vector3f(eye_part_rgb(EyePart::kPupil).data());
  Eigen::Vector3f caruncle = Eigen::Vector3f(eye_part_rgb(EyePart::kCaruncle).data());
};

/// An eye mesh's colour from its object name (eye_part_of): "pupil", "iris" or
/// "caruncle" in it picks that colour, anything else is sclera.
Eigen::Vector3f eye_colour(const std::string& object_name, const FaceColours& colours);

struct FaceRenderOptions {
  int width = 480;  ///< px
  int height = 360;
  FaceView view = FaceView::kFront;
  MeshStyle skin_style = MeshStyle::kOpaque;
  float skin_alpha = 0.35f;  ///< opacity of translucent skin
  bool show_skull = true;
  bool show_mandible = true;
  bool show_teeth = true;
  bool show_tongue = true;  ///< a simple tongue on the mandible (face_renderer.cpp)
  bool show_eyes = true;    ///< FaceBones::eyes
  /// The inner layer (needs FaceSkinGeometry::inner_W), as a wireframe, only when the
  /// skin is not opaque (an opaque skin hides it anyway).
  bool show_inner_layer = false;
  bool colour_lips = true;  ///< lip colour on the skin near the mouth slit (lip_field)
  FaceColours colours;
  RenderSettings settings;
};

class FaceRenderer {
 public:
  /// Takes the meshes, computes lip colours and the camera (framed on the skin at rest),
  /// and creates the back end (`backend`, or make_offscreen_renderer(options.settings)).
  /// Throws std::invalid_argument on inconsistent sizes, std::runtime_error from GL.
  FaceRenderer(FaceBones bones, FaceSkinGeometry skin, const FaceRenderOptions& options = {},
               std::unique_ptr<OffscreenRenderer> backend = nullptr);
  ~FaceRenderer();
  FaceRenderer(const FaceRenderer&) = delete;
  FaceRenderer& operator=(const FaceRenderer&) = delete;

  /// One frame. x_W: outer skin node positions now, 3 per node (SkinState::x_W).
  /// X_WM: the mandible's pose now as the map from its rest-pose (file) coordinates to
  /// the world, i.e. BodyKinematics::X_WB of BodyId::kMandible (identity at t = 0, the
  /// BodyMotion convention); mandible and lower teeth are drawn at X_WM p, the skull and
  /// upper teeth at p. Normals are recomputed from x_W every call.
  Image render(const Eigen::VectorXd& x_W, const Iso3& X_WM);
  /// render() with more opaque meshes in the mouth (food: vertices in W, each with its
  /// colour), drawn with the bones and teeth, before the skin: the depth test lets them
  /// show through the open mouth and hides them behind the lips and cheeks. The meshes'
  /// vertex and triangle data must outlive the call.
  Image render(const Eigen::VectorXd& x_W, const Iso3& X_WM, const std::vector<DrawMesh>& in_mouth);
  /// render() then write_png(); throws PngError naming `png` on failure.
  void write_frame(const Eigen::VectorXd& x_W, const Iso3& X_WM, const std::filesystem::path& png);

  void set_view(FaceView view);  ///< reframes (default camera of that view)
  void set_camera(const Camera& camera);
  const Camera& camera() const;
  void set_skin_style(MeshStyle style);
  const FaceRenderOptions& options() const;
  const RendererInfo& info() const;
  /// Per skin node: 0 skin ... 1 lip (lip_weight_of its lip_field, face/lip_field.hpp);
  /// all 0 without colour_lips.
  const std::vector<float>& lip_weight() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jawsim::render
