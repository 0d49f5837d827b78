#pragma once
/// \file scene.hpp
/// A scene: what to simulate, for how long, how, and what to write. Loaded from the
/// JSON scene file of shared/contract.md, validated key by key; command-line
/// overrides replace scene values and are validated the same way.

#include "jawsim/face/face_skin.hpp"
#include "jawsim/food/food_spec.hpp"
#include "jawsim/lattice/body.hpp"
#include "jawsim/lattice/integrator.hpp"
#include "jawsim/lattice/skin_model.hpp"
#include "jawsim/lattice/skin_state.hpp"
#include "jawsim/mesh/triangle_mesh.hpp"
#include "jawsim/rig/jaw_rig_spec.hpp"

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace jawsim {

enum class SkinBackend { kLattice, kBullet };
const char* skin_backend_name(SkinBackend backend);

/// Which default camera framing the frames use (render::FaceView).
enum class RenderView { kFront, kThreeQuarter, kProfile };
/// How the outer skin is drawn (render::MeshStyle); not opaque also shows the inner layer.
enum class RenderSkin { kOpaque, kTranslucent, kWireframe };

struct OutputConfig {
  bool trace = false;       ///< write trace.csv
  bool render = false;      ///< write frames/frame_%05d.png and initial_final.png
  int render_every = 1;     ///< render every k-th output frame, >= 1
  int render_width = 480;   ///< px
  int render_height = 360;  ///< px
  RenderView render_view = RenderView::kFront;
  RenderSkin render_skin = RenderSkin::kOpaque;
  /// Time of the right-hand picture of initial_final.png; unset: the frame of widest
  /// jaw opening (scenes with a jaw), else the last frame.
  std::optional<double> key_frame_s;
  /// Views of initial_final_views.png (one row per view: the first frame and the key
  /// frame); empty: no such picture. Distinct, at most 3.
  std::vector<RenderView> figure_views;
  bool video = false;  ///< animation.mp4 from the frames (needs ffmpeg; implies render)
  bool gltf = false;   ///< animation.glb and viewer.html (jawsim/export/gltf_writer.hpp)
};

/// Rest mode (the seed's "move the outer layer until springs come to rest"): at each
/// frame the bodies move to the frame's pose and the skin relaxes in pseudo-time.
struct RestMode {
  bool enabled = false;
  RelaxConfig relax;
};

struct Scene {
  std::string file;  ///< path as given, for messages
  std::string name;
  double duration_s = 1.0;  ///< > 0
  int fps = 30;             ///< output frames per second, > 0
  IntegratorConfig integrator;
  RestMode rest;
  /// `start_at_rest`: the run starts from rest instead of from the meshes' pose: the
  /// jaw settles on its t = 0 targets first (JawRigSpec::settle_s = kStartSettleS) and
  /// the skin starts from its static equilibrium at the bodies' t = 0 pose (rest
  /// mode's static Newton solve to kStartForceTolN), velocities zero.
  bool start_at_rest = false;
  SkinBackend skin_backend = SkinBackend::kLattice;
  /// integrator.dt_s came from the command line (--dt), not the scene file: the Bullet
  /// skin's warning about a step chosen for an implicit method is then moot.
  bool dt_from_command_line = false;
  /// The outer layer lattice; never null, empty (no nodes) when the scene has no skin.
  std::shared_ptr<const SkinModel> skin;
  SkinState initial;  ///< state at t = 0
  std::optional<SinusoidalMotionSpec> kinematic_motion;
  std::optional<JawRigSpec> jaw;  ///< the jaw rig in Bullet, when the scene has a "jaw"
  std::optional<FoodSpec> food;   ///< food between the teeth (needs the jaw)
  /// Accepted but worth telling: "FILE: KEY: what" (the CLI prints them, summary.json
  /// lists them).
  std::vector<std::string> warnings;
  /// The two-layer face when the skin is `skin.face` (skin then points at face->model).
  std::shared_ptr<const FaceSkin> face;
  /// Eyeballs fixed to the skull (`skin.face.eyes`), head frame, one mesh per object of
  /// the file (the bundled eyes.obj: pupil, iris and sclera of each eye); empty: none.
  /// Drawn and exported, not simulated (the skull does not move the skin's anchors
  /// differently for them).
  std::vector<TriangleMesh> eyes;
  OutputConfig output;

  /// False for a rig-only scene (no "skin"): nothing to integrate but the bodies.
  bool has_skin() const { return skin && skin->node_count() > 0; }

  /// Output frame count: frames at t = k / fps for k = 0 .. floor(duration * fps).
  int frame_count() const;
};

/// How long the jaw settles before t = 0 when the scene starts at rest, s: ten times
/// the bundled rig's closing of its 0.25 mm start gap (about 20 ms).
inline constexpr double kStartSettleS = 0.2;

/// The largest net force per node the start's equilibrium leaves, N (rest mode's
/// default): on eat.json the start is then within 0.002 mm RMS of the equilibrium
/// solved to 1e-8 N, where 1e-3 N leaves 0.013 mm.
inline constexpr double kStartForceTolN = 1e-4;

/// Reads and validates a scene file. Throws InputError naming the file, the key path
/// and the problem.
Scene load_scene(const std::filesystem::path& file);
/// The same from JSON text; `file_label` names the source in messages.
Scene parse_scene(const std::string& json_text, const std::string& file_label);

/// Command-line values that replace the scene's (unset = keep the scene's).
struct Overrides {
  std::optional<Method> method;
  std::optional<double> dt_s;
  std::optional<bool> adaptive;
  std::optional<double> rtol;
  std::optional<double> atol_m;
  std::optional<SkinBackend> skin;
  std::optional<double> duration_s;
  std::optional<int> fps;
  std::optional<double> max_wall_s;  ///< --max-wall-s: wall-clock budget of the run, s
  bool trace = false;
  bool gltf = false;       ///< --gltf: animation.glb and viewer.html
  bool no_sleep = false;   ///< --no-sleep: integrator.sleeping off (every node integrated)
  bool render = false;     ///< --render
  bool video = false;      ///< --video (implies --render)
  bool no_render = false;  ///< --no-render: wins over the scene, --render and --video
};

/// Applies overrides and re-validates; throws InputError("command line", "--dt", ...).
/// Ends with add_solver_warnings.
void apply_overrides(Scene& scene, const Overrides& overrides);

/// Adds to scene.warnings (replacing its own earlier ones) what the chosen solver will
/// do differently from what the scene asks: a fixed-step explicit method whose dt_s
/// exceeds the stability limit estimated from the skin (stability_estimate.hpp), and
/// an implicit method on a scene that enables sleeping (implicit methods integrate
/// every node).
void add_solver_warnings(Scene& scene);

}  // namespace jawsim
