// Scene loading: values land where they should, and every validation names the
// file, the key path and the problem (exact messages are part of the interface).

#include "jawsim/base/errors.hpp"
#include "jawsim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace jawsim {
namespace {

using nlohmann::json;

json two_nodes() {
  return json::parse(R"({
    "name": "two nodes", "duration_s": 1.0, "fps": 10, "gravity": [0, 0, 0],
    "integrator": {"method": "rk4", "adaptive": false, "dt_s": 0.001},
    "skin": {"lattice": {
      "nodes": [{"x": [0.1, 0, 0], "v": [0, 0, 0], "mass_kg": 1.0},
                {"x": [0.2, 0, 0], "mass_kg": 0.5}],
      "springs": [{"a": 0, "b": 1, "ks": 100.0, "kd": 0.0, "rest_m": 0.05}],
      "anchors": [{"node": 0, "body": "world", "point": [0, 0, 0], "ks": 100.0}],
      "node_damping": 0.0}}})");
}

std::string error_of(const json& scene) {
  try {
    parse_scene(scene.dump(), "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

std::string error_of_text(const std::string& text) {
  try {
    parse_scene(text, "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scene, LoadsTheContractExample) {
  const Scene s = parse_scene(two_nodes().dump(), "s.json");
  EXPECT_EQ(s.name, "two nodes");
  EXPECT_EQ(s.frame_count(), 11);
  EXPECT_EQ(s.skin->node_count(), 2);
  EXPECT_EQ(s.skin->springs[0].rest_m, 0.05);
  EXPECT_EQ(s.skin->anchors[0].rest_m, 0.1);  // defaults to the distance at t = 0
  EXPECT_EQ(s.integrator.method, Method::kRk4);
  EXPECT_EQ(s.initial.x(1), Eigen::Vector3d(0.2, 0, 0));
}

TEST(Scene, BundledScenesLoad) {
  for (const char* name : {"two_node_chain.json", "lattice_chew.json", "jaw_open_close.json",
                           "jaw_chew.json", "eat.json", "chew.json"}) {
    EXPECT_NO_THROW(load_scene(std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/" + name)) << name;
  }
}

TEST(Scene, AnchorPointsMoveIntoTheBodyFrame) {
  json j = two_nodes();
  j["kinematic_motion"] = {
      {"body", "mandible"}, {"axis", {1, 0, 0}}, {"amplitude_rad", 0.3}, {"phase_rad", 1.0}};
  j["skin"]["lattice"]["anchors"][0]["body"] = "mandible";
  j["skin"]["lattice"]["anchors"][0]["point"] = {0.0, 0.02, 0.03};
  const Scene s = parse_scene(j.dump(), "s.json");
  AllBodyKinematics k;
  SinusoidalMotion(*s.kinematic_motion).kinematics(0.0, k);
  const Vec3 p_W = k[static_cast<int>(BodyId::kMandible)].point_position(s.skin->anchors[0].p_BQ);
  EXPECT_LT((p_W - Vec3(0.0, 0.02, 0.03)).norm(), 1e-15);
}

TEST(SceneErrors, MalformedJson) {
  EXPECT_EQ(error_of_text("{\"duration_s\": 1,\n  \"fps\": }"),
            "s.json: malformed JSON: parse error at line 2, column 10: syntax error while parsing "
            "value - unexpected '}'; expected '[', '{', or a literal");
}

TEST(SceneErrors, NodeIndexOutOfRange) {
  json j = two_nodes();
  j["skin"]["lattice"]["springs"].push_back({{"a", 0}, {"b", 7}, {"ks", 1.0}});
  EXPECT_EQ(error_of(j), "s.json: skin.lattice.springs[1].b: node index 7 out of range (2 nodes)");
}

TEST(SceneErrors, EachValidationNamesKeyAndProblem) {
  struct Case {
    const char* pointer;  // JSON pointer to change
    json value;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"/duration_s", -1.0, "s.json: duration_s: must be > 0, got -1"},
      {"/duration_s", "long", "s.json: duration_s: expected a number, got a string"},
      {"/fps", 2.5, "s.json: fps: expected an integer, got a non-integer number"},
      {"/fps", 0, "s.json: fps: must be in [1, 100000], got 0"},
      {"/gravity", json::array({0, 1}), "s.json: gravity: expected an array of 3 numbers"},
      {"/integrator/method", "leapfrog",
       "s.json: integrator.method: unknown method 'leapfrog' (expected euler, midpoint, rk4, "
       "backward_euler or bdf2)"},
      {"/integrator/linear_solver", "lu",
       "s.json: integrator.linear_solver: unknown linear solver 'lu' (expected ldlt, cholmod, cg "
       "or auto)"},
      {"/integrator/cg_tolerance", 1.0,
       "s.json: integrator.cg_tolerance: must be in (0, 1), got 1"},
      {"/integrator/cg_tolerance", 0.0, "s.json: integrator.cg_tolerance: must be > 0, got 0"},
      {"/integrator/linear_solver", 3,
       "s.json: integrator.linear_solver: expected a string, got a number"},
      {"/integrator/newton_tol_m", 0.0, "s.json: integrator.newton_tol_m: must be > 0, got 0"},
      {"/integrator/newton_max_iterations", 0,
       "s.json: integrator.newton_max_iterations: must be in [1, 1000], got 0"},
      {"/rest", json{{"solver", "gauss"}},
       "s.json: rest.solver: unknown rest solver 'gauss' (expected newton or relax)"},
      {"/rest", json{{"newton_max_iterations", 0}},
       "s.json: rest.newton_max_iterations: must be in [1, 100000], got 0"},
      {"/integrator/dt_s", 0.0, "s.json: integrator.dt_s: must be > 0, got 0"},
      {"/integrator/rtol", -1e-3, "s.json: integrator.rtol: must be >= 0, got -0.001"},
      {"/integrator/dt_min_s", 0.5,
       "s.json: integrator.dt_min_s: must not exceed dt_max_s (0.01 s), got 0.5"},
      {"/integrator/safety", 1.5, "s.json: integrator.safety: must be in (0, 1], got 1.5"},
      {"/integrator/adaptive", 1,
       "s.json: integrator.adaptive: expected true or false, got a number"},
      {"/skin/lattice/nodes/1/mass_kg", -0.5,
       "s.json: skin.lattice.nodes[1].mass_kg: must be > 0, got -0.5"},
      {"/skin/lattice/nodes/0/x", json::array({0, "a", 0}),
       "s.json: skin.lattice.nodes[0].x[1]: expected a number, got a string"},
      {"/skin/lattice/nodes", json::array(),
       "s.json: skin.lattice.nodes: a lattice needs at least one node"},
      {"/skin/lattice/springs/0/b", 0,
       "s.json: skin.lattice.springs[0].b: spring from node 0 to itself"},
      {"/skin/lattice/springs/0/ks", -3.0,
       "s.json: skin.lattice.springs[0].ks: must be >= 0, got -3"},
      {"/skin/lattice/springs/0/kd", -1.0,
       "s.json: skin.lattice.springs[0].kd: must be >= 0, got -1"},
      {"/skin/lattice/springs/0/rest_m", -0.1,
       "s.json: skin.lattice.springs[0].rest_m: must be >= 0, got -0.1"},
      {"/skin/lattice/springs/0/a", 0.5,
       "s.json: skin.lattice.springs[0].a: expected a node index (integer)"},
      {"/skin/lattice/anchors/0/body", "jaw",
       "s.json: skin.lattice.anchors[0].body: unknown body 'jaw' (expected world, skull or "
       "mandible)"},
      {"/skin/lattice/anchors/0/body", "mandible",
       "s.json: skin.lattice.anchors[0].body: body 'mandible' has no motion: the scene needs a "
       "'jaw' or a 'kinematic_motion' of the mandible"},
      {"/skin/lattice/anchors/0/node", 2,
       "s.json: skin.lattice.anchors[0].node: must be in [0, 1], got 2"},
      {"/skin/lattice/node_damping", -0.1,
       "s.json: skin.lattice.node_damping: must be >= 0, got -0.1"},
      {"/skin/backend", "havok",
       "s.json: skin.backend: unknown skin backend 'havok' (expected lattice or bullet)"},
      {"/colour", "red",
       "s.json: colour: unknown key (expected one of: name, duration_s, fps, gravity, integrator, "
       "rest, start_at_rest, skin, kinematic_motion, jaw, food, output)"},
      {"/skin/lattice/nodes/0/mas_kg", 1.0,
       "s.json: skin.lattice.nodes[0].mas_kg: unknown key (expected one of: x, v, mass_kg)"},
      {"/skin/grid", json::object(),
       "s.json: skin: give exactly one of 'lattice', 'grid' or 'face'"},
      {"/duration_s", 1e6,
       "s.json: duration_s: duration_s * fps gives 1e+07 frames, more than the limit of 1e+07"},
      {"/kinematic_motion",
       {{"body", "world"}},
       "s.json: kinematic_motion.body: the world cannot move"},
      {"/kinematic_motion",
       {{"axis", {0, 0, 0}}},
       "s.json: kinematic_motion.axis: must be a non-zero vector"},
      {"/rest", {{"force_tol_N", 0}}, "s.json: rest.force_tol_N: must be > 0, got 0"},
  };
  for (const Case& c : cases) {
    json j = two_nodes();
    j[json::json_pointer(c.pointer)] = c.value;
    EXPECT_EQ(error_of(j), c.message) << c.pointer;
  }
}

TEST(SceneErrors, MissingKeysAndDuplicates) {
  json j = two_nodes();
  j["skin"]["lattice"]["nodes"][0].erase("mass_kg");
  EXPECT_EQ(error_of(j), "s.json: skin.lattice.nodes[0].mass_kg: required key is missing");
  j = two_nodes();
  j.erase("skin");
  EXPECT_EQ(error_of(j), "s.json: skin: required key is missing");
  j = two_nodes();
  j["skin"]["lattice"]["springs"].push_back({{"a", 1}, {"b", 0}, {"ks", 5.0}});
  EXPECT_EQ(error_of(j), "s.json: skin.lattice.springs[1]: duplicate spring between nodes 0 and 1");
  j = two_nodes();
  j["integrator"]["rtol"] = 0.0;
  j["integrator"]["atol_m"] = 0.0;
  EXPECT_EQ(error_of(j), "s.json: integrator: rtol and atol_m are both 0: nothing to control");
  j = two_nodes();
  j["skin"]["grid"] = {{"nx", 100000}, {"ny", 100000}};
  j["skin"].erase("lattice");
  EXPECT_EQ(error_of(j),
            "s.json: skin.grid: nx * ny = 10000000000 nodes exceeds the limit of 5000000");
}

// The Bullet skin steps explicitly at the scene's fixed dt_s: a step set for an implicit
// method is named in a warning, with what to do.
TEST(Scene, TheBulletSkinAtAnImplicitMethodsStepIsWarnedAbout) {
  json j = two_nodes();
  j["integrator"] = {{"method", "bdf2"}, {"dt_s", 1.0 / 60.0}};
  Scene scene = parse_scene(j.dump(), "s.json");
  EXPECT_TRUE(scene.warnings.empty());
  scene.skin_backend = SkinBackend::kBullet;
  add_solver_warnings(scene);
  ASSERT_EQ(scene.warnings.size(), 1u);
  EXPECT_EQ(scene.warnings[0],
            "s.json: integrator.dt_s: the Bullet skin steps explicitly at the scene's dt 16.7 "
            "ms, which was chosen for bdf2; give it a step it can take with --dt (chew.json: "
            "0.0005)");
  add_solver_warnings(scene);  // a second call replaces, never repeats
  EXPECT_EQ(scene.warnings.size(), 1u);
  scene.integrator.method = Method::kRk4;
  add_solver_warnings(scene);
  EXPECT_TRUE(scene.warnings.empty());
  // A step given with --dt is the user's choice for the Bullet skin: no warning.
  Scene given = parse_scene(j.dump(), "s.json");
  Overrides o;
  o.skin = SkinBackend::kBullet;
  o.dt_s = 5e-4;
  apply_overrides(given, o);
  EXPECT_TRUE(given.warnings.empty());
  Overrides only_skin;
  only_skin.skin = SkinBackend::kBullet;
  Scene kept = parse_scene(j.dump(), "s.json");
  apply_overrides(kept, only_skin);
  EXPECT_EQ(kept.warnings.size(), 1u);
}

TEST(Scene, RenderKeysLandInTheOutputConfig) {
  json j = two_nodes();
  EXPECT_FALSE(parse_scene(j.dump(), "s.json").output.render);
  j["output"] = {{"render", true},
                 {"render_every", 3},
                 {"render_width", 320},
                 {"render_height", 240},
                 {"render_view", "three_quarter"},
                 {"render_skin", "wireframe"},
                 {"key_frame_s", 0.5},
                 {"video", true},
                 {"figure_views", {"three_quarter", "front"}}};
  const OutputConfig o = parse_scene(j.dump(), "s.json").output;
  EXPECT_EQ(o.figure_views,
            (std::vector<RenderView>{RenderView::kThreeQuarter, RenderView::kFront}));
  EXPECT_TRUE(o.render);
  EXPECT_EQ(o.render_every, 3);
  EXPECT_EQ(o.render_width, 320);
  EXPECT_EQ(o.render_height, 240);
  EXPECT_EQ(o.render_view, RenderView::kThreeQuarter);
  EXPECT_EQ(o.render_skin, RenderSkin::kWireframe);
  EXPECT_EQ(o.key_frame_s, 0.5);
  EXPECT_TRUE(o.video);
  // The video is made from the frames: video alone turns rendering on.
  j["output"] = {{"video", true}};
  EXPECT_TRUE(parse_scene(j.dump(), "s.json").output.render);
}

TEST(SceneErrors, RenderKeysNameKeyAndProblem) {
  struct Case {
    const char* pointer;
    json value;
    const char* message;
  };
  const std::vector<Case> cases = {
      {"/output/render", "yes", "s.json: output.render: expected true or false, got a string"},
      {"/output/render_every", 0, "s.json: output.render_every: must be in [1, 100000], got 0"},
      {"/output/render_width", 8, "s.json: output.render_width: must be in [16, 4096], got 8"},
      {"/output/render_height", 240.5,
       "s.json: output.render_height: expected an integer, got a non-integer number"},
      {"/output/render_view", "side",
       "s.json: output.render_view: unknown view 'side' (expected front, three_quarter or "
       "profile)"},
      {"/output/render_skin", "glass",
       "s.json: output.render_skin: unknown skin style 'glass' (expected opaque, translucent or "
       "wireframe)"},
      {"/output/key_frame_s", -0.1, "s.json: output.key_frame_s: must be >= 0, got -0.1"},
      {"/output/key_frame_s", 5.0,
       "s.json: output.key_frame_s: must not exceed duration_s (1 s), got 5"},
      {"/output/video", 1, "s.json: output.video: expected true or false, got a number"},
      {"/output/frames", true,
       "s.json: output.frames: unknown key (expected one of: trace, render, render_every, "
       "render_width, render_height, render_view, render_skin, key_frame_s, video, gltf, "
       "figure_views)"},
      {"/output/figure_views", "front",
       "s.json: output.figure_views: expected an array, got a string"},
      {"/output/figure_views", json::array(),
       "s.json: output.figure_views: expected 1 to 3 views, got 0"},
      {"/output/figure_views",
       {"front", "profile", "three_quarter", "front"},
       "s.json: output.figure_views: expected 1 to 3 views, got 4"},
      {"/output/figure_views",
       {"front", "side"},
       "s.json: output.figure_views[1]: unknown view 'side' (expected front, three_quarter or "
       "profile)"},
      {"/output/figure_views",
       {"profile", "profile"},
       "s.json: output.figure_views[1]: view given twice"},
  };
  for (const Case& c : cases) {
    json j = two_nodes();
    j[json::json_pointer(c.pointer)] = c.value;
    EXPECT_EQ(error_of(j), c.message) << c.pointer;
  }
  json j = two_nodes();
  j["output"] = {{"render", false}, {"video", true}};
  EXPECT_EQ(error_of(j),
            "s.json: output.video: needs output.render (the video is made from the frames)");
}

TEST(Scene, RenderOverrides) {
  json j = two_nodes();
  j["output"] = {{"render", true}, {"video", true}};
  Scene s = parse_scene(j.dump(), "s.json");
  Overrides o;
  o.no_render = true;
  apply_overrides(s, o);
  EXPECT_FALSE(s.output.render);
  EXPECT_FALSE(s.output.video);
  o = Overrides{};
  o.video = true;  // implies --render
  apply_overrides(s, o);
  EXPECT_TRUE(s.output.render);
  EXPECT_TRUE(s.output.video);
  s = parse_scene(two_nodes().dump(), "s.json");
  o = Overrides{};
  o.render = true;
  apply_overrides(s, o);
  EXPECT_TRUE(s.output.render);
  EXPECT_FALSE(s.output.video);
}

TEST(SceneErrors, FilesThatCannotBeRead) {
  try {
    load_scene("/nonexistent/scene.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/nonexistent/scene.json: cannot open the scene file");
  }
  try {
    load_scene("/tmp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "/tmp: is a directory, not a scene file");
  }
}

TEST(SceneErrors, OverridesAreValidated) {
  Scene s = parse_scene(two_nodes().dump(), "s.json");
  auto error_of_override = [&](const Overrides& o) {
    try {
      apply_overrides(s, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  Overrides o;
  o.dt_s = -1.0;
  EXPECT_EQ(error_of_override(o), "command line: --dt: must be a finite number > 0, got -1");
  o = Overrides{};
  o.rtol = std::nan("");
  EXPECT_EQ(error_of_override(o), "command line: --rtol: must be a finite number >= 0, got nan");
  o = Overrides{};
  o.fps = 0;
  EXPECT_EQ(error_of_override(o), "command line: --fps: must be an integer > 0");
  o = Overrides{};
  o.method = Method::kEuler;
  o.dt_s = 1e-4;
  o.adaptive = true;
  o.trace = true;
  EXPECT_EQ(error_of_override(o), "(no error)");
  EXPECT_EQ(s.integrator.method, Method::kEuler);
  EXPECT_EQ(s.integrator.dt_s, 1e-4);
  EXPECT_TRUE(s.integrator.adaptive);
  EXPECT_TRUE(s.output.trace);
}

}  // namespace
}  // namespace jawsim
