#include "jawsim/scene/scene.hpp"

#include "face_scene.hpp"
#include "food_scene.hpp"
#include "jaw_scene.hpp"
#include "jawsim/lattice/lattice_builders.hpp"
#include "json_parse.hpp"
#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unordered_set>

namespace jawsim {

namespace fs = std::filesystem;

namespace {

// Refuse sizes that would exhaust memory before anything is allocated.
constexpr int kMaxNodes = 5'000'000;
constexpr int kMaxSprings = 50'000'000;
constexpr double kMaxFrames = 10'000'000.0;

std::string str(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

IntegratorConfig read_integrator(const JsonReader& r) {
  r.expect_object({"method", "adaptive", "dt_s", "rtol", "atol_m", "dt_min_s", "dt_max_s", "safety",
                   "fac_min", "fac_max", "pi_beta", "divergence_radius_m", "max_steps",
                   "max_wall_s", "sleeping", "linear_solver", "newton_tol_m",
                   "newton_max_iterations", "cg_tolerance"});
  IntegratorConfig c;
  if (auto m = r.find("method")) {
    const std::string name = m->as_string();
    auto method = method_from_name(name);
    if (!method) m->fail("unknown method '" + name + "' (expected " + method_names_list() + ")");
    c.method = *method;
  }
  if (auto l = r.find("linear_solver")) {
    c.linear_solver =
        l->as_choice<LinearSolverKind>("linear solver", {{"ldlt", LinearSolverKind::kLdlt},
                                                         {"cholmod", LinearSolverKind::kCholmod},
                                                         {"cg", LinearSolverKind::kCg},
                                                         {"auto", LinearSolverKind::kAuto}});
  }
  c.newton_tol_m = r.number("newton_tol_m", c.newton_tol_m, Range::kPositive);
  c.newton_max_iterations = r.integer("newton_max_iterations", c.newton_max_iterations, 1, 1000);
  c.cg_tolerance = r.number("cg_tolerance", c.cg_tolerance, Range::kPositive);
  if (c.cg_tolerance >= 1.0)
    r.at("cg_tolerance").fail("must be in (0, 1), got " + str(c.cg_tolerance));
  c.adaptive = r.boolean("adaptive", c.adaptive);
  c.dt_s = r.number("dt_s", c.dt_s, Range::kPositive);
  c.rtol = r.number("rtol", c.rtol, Range::kNonNegative);
  c.atol_m = r.number("atol_m", c.atol_m, Range::kNonNegative);
  c.dt_min_s = r.number("dt_min_s", c.dt_min_s, Range::kPositive);
  c.dt_max_s = r.number("dt_max_s", c.dt_max_s, Range::kPositive);
  c.safety = r.number("safety", c.safety, Range::kPositive);
  c.fac_min = r.number("fac_min", c.fac_min, Range::kPositive);
  c.fac_max = r.number("fac_max", c.fac_max, Range::kPositive);
  c.pi_beta = r.number("pi_beta", c.pi_beta, Range::kNonNegative);
  c.divergence_radius_m = r.number("divergence_radius_m", 0.0, Range::kPositive);
  c.max_steps = r.integer("max_steps", 100000000, 1, 2000000000);
  c.max_wall_s = r.number("max_wall_s", 0.0, Range::kPositive);  // absent: no limit
  if (auto z = r.find("sleeping")) {
    z->expect_object({"enabled", "speed_mps", "force_N", "anchor_motion_m"});
    ActivityConfig& a = c.activity;
    a.enabled = z->boolean("enabled", true);
    a.sleep_speed_mps = z->number("speed_mps", a.sleep_speed_mps, Range::kPositive);
    a.sleep_force_N = z->number("force_N", a.sleep_force_N, Range::kPositive);
    a.anchor_motion_m = z->number("anchor_motion_m", a.anchor_motion_m, Range::kPositive);
  }
  if (c.rtol + c.atol_m <= 0.0) r.fail("rtol and atol_m are both 0: nothing to control");
  if (c.dt_min_s > c.dt_max_s) {
    r.at("dt_min_s")
        .fail("must not exceed dt_max_s (" + str(c.dt_max_s) + " s), got " + str(c.dt_min_s));
  }
  if (c.safety > 1.0) r.at("safety").fail("must be in (0, 1], got " + str(c.safety));
  if (c.fac_min >= 1.0) r.at("fac_min").fail("must be in (0, 1), got " + str(c.fac_min));
  if (c.fac_max <= 1.0) r.at("fac_max").fail("must be > 1, got " + str(c.fac_max));
  return c;
}

RestMode read_rest(const JsonReader& r) {
  r.expect_object({"enabled", "solver", "speed_tol_mps", "force_tol_N", "max_steps_per_frame",
                   "newton_max_iterations"});
  RestMode rest;
  rest.enabled = r.boolean("enabled", true);
  if (auto s = r.find("solver")) {
    rest.relax.solver = s->as_choice<RestSolver>(
        "rest solver", {{"newton", RestSolver::kNewton}, {"relax", RestSolver::kRelax}});
  }
  rest.relax.newton_max_iterations =
      r.integer("newton_max_iterations", rest.relax.newton_max_iterations, 1, 100000);
  rest.relax.speed_tol_mps = r.number("speed_tol_mps", rest.relax.speed_tol_mps, Range::kPositive);
  rest.relax.force_tol_N = r.number("force_tol_N", rest.relax.force_tol_N, Range::kPositive);
  rest.relax.max_steps = r.integer("max_steps_per_frame", 20000, 1, 100000000);
  return rest;
}

BodyId read_body(const JsonReader& r) {
  const std::string name = r.as_string();
  auto body = body_from_name(name);
  if (!body) r.fail("unknown body '" + name + "' (expected world, skull or mandible)");
  return *body;
}

std::optional<SinusoidalMotionSpec> read_kinematic_motion(const JsonReader& r) {
  r.expect_object(
      {"body", "pivot_m", "axis", "amplitude_rad", "translation_m", "frequency_hz", "phase_rad"});
  SinusoidalMotionSpec s;
  if (auto b = r.find("body")) s.body = read_body(*b);
  if (s.body == BodyId::kWorld) r.at("body").fail("the world cannot move");
  s.pivot_W = r.vec3("pivot_m", s.pivot_W);
  s.axis_W = r.vec3("axis", s.axis_W);
  if (s.axis_W.norm() < 1e-12) r.at("axis").fail("must be a non-zero vector");
  s.amplitude_rad = r.number("amplitude_rad", 0.0);
  s.translation_W = r.vec3("translation_m", Vec3::Zero());
  s.frequency_hz = r.number("frequency_hz", 1.0, Range::kPositive);
  s.phase_rad = r.number("phase_rad", 0.0);
  return s;
}

// Springs: indices in range, no self springs, no duplicate pairs, rest length
// defaulting to the distance at t = 0.
void read_springs(const JsonReader& r, const SkinState& s0, SkinModel& model) {
  const std::size_t count = r.expect_array();
  if (count > static_cast<std::size_t>(kMaxSprings)) {
    r.fail("too many springs (" + std::to_string(count) + ", limit " + std::to_string(kMaxSprings) +
           ")");
  }
  const int n = s0.node_count();
  std::unordered_set<unsigned long long> pairs;
  model.springs.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const JsonReader e = r.element(k);
    e.expect_object({"a", "b", "ks", "kd", "rest_m"});
    auto index = [&](const char* key) {
      const JsonReader ir = e.at(key);
      if (!ir.json().is_number_integer()) ir.fail("expected a node index (integer)");
      const long long i = ir.json().get<long long>();
      if (i < 0 || i >= n) {
        ir.fail("node index " + std::to_string(i) + " out of range (" + std::to_string(n) +
                " nodes)");
      }
      return static_cast<int>(i);
    };
    Spring s;
    s.a = index("a");
    s.b = index("b");
    if (s.a == s.b) e.at("b").fail("spring from node " + std::to_string(s.a) + " to itself");
    const auto lo = static_cast<unsigned long long>(std::min(s.a, s.b));
    const auto hi = static_cast<unsigned long long>(std::max(s.a, s.b));
    if (!pairs.insert(lo << 32 | hi).second) {
      e.fail("duplicate spring between nodes " + std::to_string(lo) + " and " + std::to_string(hi));
    }
    s.ks = e.at("ks").as_number(Range::kNonNegative);
    s.kd = e.number("kd", 0.0, Range::kNonNegative);
    s.rest_m = e.number("rest_m", (s0.x(s.a) - s0.x(s.b)).norm(), Range::kNonNegative);
    model.springs.push_back(s);
  }
}

void read_anchors(const JsonReader& r, const SkinState& s0, SkinModel& model) {
  const std::size_t count = r.expect_array();
  const int n = s0.node_count();
  for (std::size_t k = 0; k < count; ++k) {
    const JsonReader e = r.element(k);
    e.expect_object({"node", "body", "point", "ks", "kd", "rest_m"});
    Anchor a;
    const JsonReader nr = e.at("node");
    a.node = nr.as_int(0, std::max(0, n - 1));
    a.body = read_body(e.at("body"));
    a.p_BQ = e.at("point").as_vec3();  // world at t = 0; moved into the body frame later
    a.ks = e.at("ks").as_number(Range::kNonNegative);
    a.kd = e.number("kd", 0.0, Range::kNonNegative);
    a.rest_m = e.number("rest_m", (s0.x(a.node) - a.p_BQ).norm(), Range::kNonNegative);
    model.anchors.push_back(a);
  }
}

void read_nodes(const JsonReader& r, SkinState& s0, SkinModel& model) {
  const std::size_t count = r.expect_array();
  if (count == 0) r.fail("a lattice needs at least one node");
  if (count > static_cast<std::size_t>(kMaxNodes)) {
    r.fail("too many nodes (" + std::to_string(count) + ", limit " + std::to_string(kMaxNodes) +
           ")");
  }
  const int n = static_cast<int>(count);
  s0.x_W.resize(3 * n);
  s0.v_W.resize(3 * n);
  model.mass_kg.resize(n);
  for (int i = 0; i < n; ++i) {
    const JsonReader e = r.element(static_cast<std::size_t>(i));
    e.expect_object({"x", "v", "mass_kg"});
    s0.x(i) = e.at("x").as_vec3();
    s0.v(i) = e.vec3("v", Vec3::Zero());
    model.mass_kg[i] = e.at("mass_kg").as_number(Range::kPositive);
  }
}

void read_inline_lattice(const JsonReader& r, SkinState& s0, SkinModel& model) {
  r.expect_object({"nodes", "springs", "anchors", "node_damping"});
  read_nodes(r.at("nodes"), s0, model);
  if (auto s = r.find("springs")) read_springs(*s, s0, model);
  if (auto a = r.find("anchors")) read_anchors(*a, s0, model);
  model.node_damping = r.number("node_damping", 0.0, Range::kNonNegative);
}

void read_grid_lattice(const JsonReader& r, SkinState& s0, SkinModel& model) {
  r.expect_object({"nx", "ny", "spacing_m", "origin_m", "mass_kg", "ks", "kd", "diagonals",
                   "bending", "anchor_ks", "anchor_kd", "anchor_depth_m", "split_y_m", "lower_body",
                   "upper_body", "node_damping"});
  GridLatticeSpec g;
  g.nx = r.integer("nx", g.nx, 1, kMaxNodes);
  g.ny = r.integer("ny", g.ny, 1, kMaxNodes);
  if (static_cast<long long>(g.nx) * g.ny > kMaxNodes) {
    r.fail("nx * ny = " + std::to_string(static_cast<long long>(g.nx) * g.ny) +
           " nodes exceeds the limit of " + std::to_string(kMaxNodes));
  }
  g.spacing_m = r.number("spacing_m", g.spacing_m, Range::kPositive);
  g.origin_m = r.vec3("origin_m", g.origin_m);
  g.mass_kg = r.number("mass_kg", g.mass_kg, Range::kPositive);
  g.ks = r.number("ks", g.ks, Range::kNonNegative);
  g.kd = r.number("kd", g.kd, Range::kNonNegative);
  g.diagonals = r.boolean("diagonals", g.diagonals);
  g.bending = r.boolean("bending", g.bending);
  g.anchor_ks = r.number("anchor_ks", g.anchor_ks, Range::kNonNegative);
  g.anchor_kd = r.number("anchor_kd", g.anchor_kd, Range::kNonNegative);
  g.anchor_depth_m = r.number("anchor_depth_m", g.anchor_depth_m, Range::kNonNegative);
  g.split_y_m = r.number("split_y_m", g.split_y_m);
  if (auto b = r.find("lower_body")) g.lower_body = read_body(*b);
  if (auto b = r.find("upper_body")) g.upper_body = read_body(*b);
  g.node_damping = r.number("node_damping", g.node_damping, Range::kNonNegative);
  model = make_grid_lattice(g, &s0);
}

// The skin: exactly one of an inline lattice or a generated grid.
void read_skin(const JsonReader& r, Scene& scene, SkinModel& model, const Vec3& gravity) {
  r.expect_object({"lattice", "grid", "face", "backend"});
  if (auto b = r.find("backend")) {
    scene.skin_backend = b->as_choice<SkinBackend>(
        "skin backend", {{"lattice", SkinBackend::kLattice}, {"bullet", SkinBackend::kBullet}});
  }
  const int kinds = (r.has("lattice") ? 1 : 0) + (r.has("grid") ? 1 : 0) + (r.has("face") ? 1 : 0);
  if (kinds != 1) r.fail("give exactly one of 'lattice', 'grid' or 'face'");
  if (r.has("lattice")) {
    read_inline_lattice(r.at("lattice"), scene.initial, model);
  } else if (r.has("grid")) {
    read_grid_lattice(r.at("grid"), scene.initial, model);
  } else {
    const fs::path scene_dir = fs::path(scene.file).parent_path();
    auto face = std::make_shared<FaceSkin>(
        read_face(r.at("face"), scene_dir, gravity, scene.eyes,
                  scene.jaw ? scene.jaw->geometry.get() : nullptr, scene.warnings));
    scene.initial = face->initial;
    model = face->model;
    scene.face = std::move(face);
  }
}

// Every body an anchor names must have something that moves it.
void check_bodies_available(const JsonReader& root, const Scene& scene, const SkinModel& model) {
  for (std::size_t k = 0; k < model.anchors.size(); ++k) {
    if (model.anchors[k].body != BodyId::kMandible) continue;
    if (scene.jaw) continue;  // the jaw rig moves the mandible
    if (scene.kinematic_motion && scene.kinematic_motion->body == BodyId::kMandible) continue;
    const JsonReader skin = root.at("skin");
    const std::string where = skin.has("lattice")
                                  ? "skin.lattice.anchors[" + std::to_string(k) + "].body"
                              : skin.has("face") ? "skin.face"
                                                 : "skin.grid.lower_body";
    throw InputError(scene.file, where,
                     "body 'mandible' has no motion: the scene needs a 'jaw' or a "
                     "'kinematic_motion' of the mandible");
  }
}

// "output": what to write besides summary.json. The render keys are read even when
// render is off, so a typo fails the same way either way.
OutputConfig read_output(const JsonReader& r, double duration_s) {
  r.expect_object({"trace", "render", "render_every", "render_width", "render_height",
                   "render_view", "render_skin", "key_frame_s", "video", "gltf", "figure_views"});
  OutputConfig o;
  o.trace = r.boolean("trace", false);
  o.gltf = r.boolean("gltf", false);
  o.video = r.boolean("video", false);
  // The video is made from the frames: video alone turns rendering on.
  o.render = r.boolean("render", o.video);
  if (o.video && !o.render)
    r.at("video").fail("needs output.render (the video is made from the frames)");
  o.render_every = r.integer("render_every", o.render_every, 1, 100000);
  o.render_width = r.integer("render_width", o.render_width, 16, 4096);
  o.render_height = r.integer("render_height", o.render_height, 16, 4096);
  auto view_of = [](const JsonReader& v) {
    return v.as_choice<RenderView>("view", {{"front", RenderView::kFront},
                                            {"three_quarter", RenderView::kThreeQuarter},
                                            {"profile", RenderView::kProfile}});
  };
  if (auto v = r.find("render_view")) o.render_view = view_of(*v);
  if (auto f = r.find("figure_views")) {
    const std::size_t n = f->expect_array();
    if (n == 0 || n > 3) f->fail("expected 1 to 3 views, got " + std::to_string(n));
    for (std::size_t i = 0; i < n; ++i) {
      const RenderView v = view_of(f->element(i));
      if (std::find(o.figure_views.begin(), o.figure_views.end(), v) != o.figure_views.end())
        f->element(i).fail("view given twice");
      o.figure_views.push_back(v);
    }
  }
  if (auto k = r.find("render_skin")) {
    o.render_skin =
        k->as_choice<RenderSkin>("skin style", {{"opaque", RenderSkin::kOpaque},
                                                {"translucent", RenderSkin::kTranslucent},
                                                {"wireframe", RenderSkin::kWireframe}});
  }
  if (auto k = r.find("key_frame_s")) {
    o.key_frame_s = k->as_number(Range::kNonNegative);
    if (*o.key_frame_s > duration_s) {
      k->fail("must not exceed duration_s (" + str(duration_s) + " s), got " + str(*o.key_frame_s));
    }
  }
  return o;
}

void validate_frames(const JsonReader& root, const Scene& scene) {
  const double frames = std::floor(scene.duration_s * scene.fps + 1e-9) + 1.0;
  if (frames > kMaxFrames) {
    root.at("duration_s")
        .fail("duration_s * fps gives " + str(frames) + " frames, more than the limit of " +
              str(kMaxFrames));
  }
}

// trace.csv holds a row of about 80 bytes per node per frame: refuse a trace that
// would fill a disk (1e9 rows is about 80 GB) before the run starts, not hours into it.
constexpr double kMaxTraceRows = 1e9;

std::string trace_too_large(const Scene& scene) {
  if (!scene.output.trace || !scene.skin) return {};
  const double rows = static_cast<double>(scene.skin->node_count()) * scene.frame_count();
  if (rows <= kMaxTraceRows) return {};
  return "a trace of " + std::to_string(scene.skin->node_count()) + " nodes x " +
         std::to_string(scene.frame_count()) + " frames has " + str(rows) + " rows (about " +
         str(rows * 80e-9) + " GB), more than the limit of " + str(kMaxTraceRows);
}

}  // namespace

const char* skin_backend_name(SkinBackend backend) {
  return backend == SkinBackend::kBullet ? "bullet" : "lattice";
}

int Scene::frame_count() const {
  return static_cast<int>(std::floor(duration_s * fps + 1e-9)) + 1;
}

Scene parse_scene(const std::string& json_text, const std::string& file_label) {
  const nlohmann::json doc = parse_json_strict(json_text, file_label);
  Scene scene;
  scene.file = file_label;
  const JsonReader root(doc, "", scene.file);
  root.expect_object({"name", "duration_s", "fps", "gravity", "integrator", "rest", "start_at_rest",
                      "skin", "kinematic_motion", "jaw", "food", "output"});
  scene.name = root.string("name", "");
  scene.duration_s = root.number("duration_s", scene.duration_s, Range::kPositive);
  scene.fps = root.integer("fps", scene.fps, 1, 100000);
  validate_frames(root, scene);
  if (auto i = root.find("integrator")) scene.integrator = read_integrator(*i);
  if (auto r = root.find("rest")) scene.rest = read_rest(*r);
  scene.start_at_rest = root.boolean("start_at_rest", false);
  if (auto m = root.find("kinematic_motion")) scene.kinematic_motion = read_kinematic_motion(*m);
  if (auto o = root.find("output")) scene.output = read_output(*o, scene.duration_s);
  const Vec3 gravity = root.vec3("gravity", Vec3::Zero());
  if (auto j = root.find("jaw")) {
    if (scene.kinematic_motion) {
      root.at("kinematic_motion")
          .fail("cannot be combined with 'jaw' (the jaw rig moves the mandible)");
    }
    scene.jaw =
        read_jaw(*j, std::filesystem::path(file_label).parent_path(), gravity, scene.warnings);
    if (scene.start_at_rest) scene.jaw->settle_s = kStartSettleS;
  }
  if (auto f = root.find("food")) {
    if (!scene.jaw) f->fail("food needs a 'jaw': the teeth are what chew it");
    scene.food = read_food(*f, std::filesystem::path(file_label).parent_path(), *scene.jaw);
    scene.jaw->bullet.deformable_world = true;  // the food is a soft body in the rig's world
  }
  SkinModel model;
  // A rig-only scene may omit the skin; without a jaw the skin is what runs.
  if (root.has("skin") || !scene.jaw) read_skin(root.at("skin"), scene, model, gravity);
  model.gravity = gravity;
  check_bodies_available(root, scene, model);
  if (scene.rest.enabled && model.node_count() == 0) {
    root.at("rest").fail("rest mode relaxes a skin: the scene has no 'skin'");
  }
  // Anchor points were given in world coordinates at t = 0, which are also their body
  // frame coordinates: every BodyMotion has X_WB(0) = identity (body.hpp).
  finalize_skin_model(model);
  if (scene.face) {
    scene.skin = std::shared_ptr<const SkinModel>(scene.face, &scene.face->model);
  } else {
    scene.skin = std::make_shared<const SkinModel>(std::move(model));
  }
  scene.initial.t_s = 0.0;
  if (const std::string big = trace_too_large(scene); !big.empty())
    throw InputError(scene.file, "output.trace", big);
  return scene;
}

Scene load_scene(const std::filesystem::path& file) {
  const std::string label = file.string();
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) {
    throw InputError(label, "", "is a directory, not a scene file");
  }
  // Refused before reading: a scene file this large is a mistake (a mesh or trace
  // passed as the scene), and reading it would cost its size several times over.
  constexpr std::uintmax_t kMaxSceneBytes = 256u << 20;
  if (const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
      !ec && bytes > kMaxSceneBytes) {
    throw InputError(label, "",
                     "the scene file has " + std::to_string(bytes >> 20) +
                         " MiB, more than the limit of 256 MiB");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(label, "", "cannot open the scene file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(label, "", "cannot read the scene file");
  return parse_scene(text.str(), label);
}

void apply_overrides(Scene& scene, const Overrides& o) {
  const std::string cl = "command line";
  auto positive = [&](const std::optional<double>& v, const char* flag) {
    if (v && !(std::isfinite(*v) && *v > 0.0)) {
      throw InputError(cl, flag, "must be a finite number > 0, got " + str(*v));
    }
  };
  auto non_negative = [&](const std::optional<double>& v, const char* flag) {
    if (v && !(std::isfinite(*v) && *v >= 0.0)) {
      throw InputError(cl, flag, "must be a finite number >= 0, got " + str(*v));
    }
  };
  positive(o.dt_s, "--dt");
  positive(o.duration_s, "--duration");
  positive(o.max_wall_s, "--max-wall-s");
  non_negative(o.rtol, "--rtol");
  non_negative(o.atol_m, "--atol");
  if (o.fps && *o.fps <= 0) throw InputError(cl, "--fps", "must be an integer > 0");
  IntegratorConfig& c = scene.integrator;
  if (o.method) c.method = *o.method;
  if (o.dt_s) {
    c.dt_s = *o.dt_s;
    scene.dt_from_command_line = true;
  }
  if (o.adaptive) c.adaptive = *o.adaptive;
  if (o.rtol) c.rtol = *o.rtol;
  if (o.atol_m) c.atol_m = *o.atol_m;
  if (o.max_wall_s) c.max_wall_s = *o.max_wall_s;
  if (o.skin) scene.skin_backend = *o.skin;
  if (o.duration_s) scene.duration_s = *o.duration_s;
  if (o.fps) scene.fps = *o.fps;
  if (o.trace) scene.output.trace = true;
  if (o.gltf) scene.output.gltf = true;
  if (o.no_sleep) c.activity.enabled = false;
  if (o.render || o.video) scene.output.render = true;
  if (o.video) scene.output.video = true;
  if (o.no_render) scene.output.render = scene.output.video = false;
  if (c.rtol + c.atol_m <= 0.0) {
    throw InputError(cl, o.rtol ? "--rtol" : "--atol",
                     "rtol and atol are both 0: nothing to control");
  }
  if (std::floor(scene.duration_s * scene.fps + 1e-9) + 1.0 > kMaxFrames) {
    throw InputError(cl, o.fps ? "--fps" : "--duration",
                     "duration * fps gives more than " + str(kMaxFrames) + " frames");
  }
  if (const std::string big = trace_too_large(scene); !big.empty()) {
    throw InputError(cl, o.trace ? "--trace" : (o.fps ? "--fps" : "--duration"), big);
  }
  add_solver_warnings(scene);
}

}  // namespace jawsim
