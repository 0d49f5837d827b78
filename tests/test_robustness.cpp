// Robustness of `jawsim run` as users meet it: every bad input refused with exit 2 and
// one line naming file, key and problem while an earlier result stays untouched; the
// wall-time and step caps; SIGINT and SIGTERM abandoning a run cleanly; the same scene
// giving byte-identical results twice; the mesh checks and the joint-limit policies.

#include "jawsim/base/errors.hpp"
#include "jawsim/base/output_file.hpp"
#include "jawsim/base/run_limits.hpp"
#include "jawsim/mesh/mesh_checks.hpp"
#include "jawsim/run/runner.hpp"
#include "jawsim/scene/scene.hpp"

#include "cli_support.hpp"
#include "former_eat_integrator.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <thread>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;
using jawsim::testing::load_json;
using jawsim::testing::Outcome;
using jawsim::testing::read_file;
using nlohmann::json;

const fs::path kAssets = JAWSIM_SOURCE_ASSETS;

using jawsim::testing::chain_scene;

// A 3 x 3 vertex sheet, 1 cm apart in z = 0: eight triangles, the bottom row the lower
// face (parting plane y = 9 mm).
std::string sheet_vertices() {
  std::string v;
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 3; ++x)
      v += "v " + std::to_string(0.01 * x) + " " + std::to_string(0.01 * y) + " 0\n";
  return v;
}
std::string sheet_faces() {
  std::string f;
  for (int y = 0; y < 2; ++y) {
    for (int x = 0; x < 2; ++x) {
      const int a = 1 + 3 * y + x, b = a + 1, c = a + 3, d = c + 1;  // OBJ counts from 1
      f += "f " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(d) + "\n";
      f += "f " + std::to_string(a) + " " + std::to_string(d) + " " + std::to_string(c) + "\n";
    }
  }
  return f;
}

json face_scene(const fs::path& mesh) {
  return {{"duration_s", 0.1},
          {"fps", 10},
          {"integrator", {{"dt_s", 0.001}}},
          {"kinematic_motion", {{"body", "mandible"}}},
          {"skin",
           {{"face",
             {{"mesh", mesh.string()},
              {"regions", "parting_plane"},
              {"parting_plane", {{"point_m", {0, 0.009, 0}}, {"normal", {0, -1, 0}}}}}}}}};
}

// The bundled open-close rig scene; its mesh paths default to the bundled meshes.
json rig_scene() {
  json j = load_json(kAssets / "scenes" / "jaw_open_close.json");
  j["jaw"].erase("meshes");
  return j;
}

class Robustness : public jawsim::testing::CliTest {
 protected:
  // An earlier result under --out that a refused or interrupted run must leave alone.
  fs::path earlier_result() {
    const fs::path out = dir_ / "out";
    fs::create_directories(out);
    std::ofstream(out / "summary.json") << "earlier\n";
    return out;
  }
  bool earlier_result_intact() const {
    const fs::path out = dir_ / "out";
    int files = 0;
    for (const auto& e : fs::directory_iterator(out)) files += e.is_regular_file() ? 1 : 0;
    return files == 1 && read_file(out / "summary.json") == "earlier\n";
  }
  std::string run(const fs::path& scene, const std::string& flags = "") const {
    return "run '" + scene.string() + "' --out '" + (dir_ / "out").string() + "' " + flags;
  }
};

// ---------------------------------------------------------------------------------
// Bad input: exit 2, exactly one line on stderr, the earlier result untouched.

struct BadInput {
  const char* what;
  std::string scene_text;  // the scene file's contents
  std::string mesh_text;   // written to mesh.obj when not empty
  std::string flags;       // extra command-line flags
  std::string message;     // stderr after "jawsim: ", with "@" for the scene path
};

std::vector<BadInput> bad_inputs(const fs::path& dir) {
  const std::string mesh = (dir / "mesh.obj").string();
  auto chain = [](const char* pointer, const json& value) {
    json j = chain_scene();
    j[json::json_pointer(pointer)] = value;
    return j.dump();
  };
  auto chain_with = [](const std::function<void(json&)>& edit) {
    json j = chain_scene();
    edit(j);
    return j.dump();
  };
  auto rig = [](const std::function<void(json&)>& edit) {
    json j = rig_scene();
    edit(j);
    return j.dump();
  };
  const std::string face = face_scene(dir / "mesh.obj").dump();
  const std::string chain_text = chain_scene().dump();
  return {
      {"malformed JSON", "{\"duration_s\": 1,", "", "",
       "@: malformed JSON: parse error at line 1, column 18: syntax error while parsing object "
       "key - unexpected end of input; expected string literal"},
      {"wrong type", chain("/fps", "fast"), "", "", "@: fps: expected an integer, got a string"},
      {"missing key",
       chain_with([](json& j) { j["skin"]["lattice"]["nodes"][1].erase("mass_kg"); }), "", "",
       "@: skin.lattice.nodes[1].mass_kg: required key is missing"},
      {"unknown key", chain("/integrator/dt", 0.001), "", "",
       "@: integrator.dt: unknown key (expected one of: method, adaptive, dt_s, rtol, atol_m, "
       "dt_min_s, dt_max_s, safety, fac_min, fac_max, pi_beta, divergence_radius_m, max_steps, "
       "max_wall_s, sleeping, linear_solver, newton_tol_m, newton_max_iterations, "
       "cg_tolerance)"},
      {"key given twice",
       std::string(chain_text).replace(chain_text.find("\"fps\":20"), 8, "\"fps\":20,\"fps\":30"),
       "", "", "@: fps: key given twice in one object"},
      {"infinite number",
       std::string(chain_text).replace(chain_text.find("\"fps\":20"), 8, "\"fps\":1e999"), "", "",
       "@: fps: malformed JSON: number overflow parsing '1e999'"},
      {"nesting", std::string(100, '[') + std::string(100, ']'), "", "",
       "@: [0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0][0]...: nesting deeper than "
       "64 levels"},
      {"negative mass", chain("/skin/lattice/nodes/0/mass_kg", -1.0), "", "",
       "@: skin.lattice.nodes[0].mass_kg: must be > 0, got -1"},
      {"negative stiffness", chain("/skin/lattice/springs/0/ks", -1.0), "", "",
       "@: skin.lattice.springs[0].ks: must be >= 0, got -1"},
      {"negative damping", chain("/skin/lattice/anchors/0/kd", -1.0), "", "",
       "@: skin.lattice.anchors[0].kd: must be >= 0, got -1"},
      {"zero step", chain("/integrator/dt_s", 0.0), "", "",
       "@: integrator.dt_s: must be > 0, got 0"},
      {"negative tolerance", chain("/integrator/rtol", -1e-6), "", "",
       "@: integrator.rtol: must be >= 0, got -1e-06"},
      {"node index out of range", chain("/skin/lattice/springs/0/b", 2), "", "",
       "@: skin.lattice.springs[0].b: node index 2 out of range (2 nodes)"},
      {"spring to itself", chain("/skin/lattice/springs/0/b", 0), "", "",
       "@: skin.lattice.springs[0].b: spring from node 0 to itself"},
      {"duplicate spring", chain("/skin/lattice/springs/1", json{{"a", 1}, {"b", 0}, {"ks", 1.0}}),
       "", "", "@: skin.lattice.springs[1]: duplicate spring between nodes 0 and 1"},
      {"unknown body", chain("/skin/lattice/anchors/0/body", "maxilla"), "", "",
       "@: skin.lattice.anchors[0].body: unknown body 'maxilla' (expected world, skull or "
       "mandible)"},
      {"limits reversed", rig([](json& j) {
         j["jaw"]["joint"]["opening_deg"] = {30, -2};
       }),
       "", "",
       "@: jaw.joint.opening_deg: lower 30 is above upper -2 (write \"free\" for an unlimited "
       "axis)"},
      {"missing mesh", face, "", "", "@: skin.face.mesh: mesh file '" + mesh + "' does not exist"},
      {"mesh without faces", face, sheet_vertices(), "",
       "@: skin.face.mesh: mesh file '" + mesh + "' has no triangles"},
      {"unreadable mesh", face, "this is not a mesh\n", "",
       "@: skin.face.mesh: mesh file '" + mesh + "' has no triangles"},
      {"degenerate triangle", face, sheet_vertices() + sheet_faces() + "f 1 2 3\n", "",
       "@: skin.face.mesh: mesh file '" + mesh +
           "': a triangle has zero area (degenerate): (0, 0, 0), (0.01, 0, 0), (0.02, 0, 0)"},
      {"triangle repeating a vertex", face, sheet_vertices() + sheet_faces() + "f 1 1 5\n", "",
       "@: skin.face.mesh: mesh file '" + mesh +
           "': a triangle uses one vertex twice: (0, 0, 0), (0, 0, 0), (0.01, 0.01, 0)"},
      {"non-manifold edge", face,
       sheet_vertices() + "v 0.005 0.005 0.01\n" + sheet_faces() + "f 1 5 10\n", "",
       "@: skin.face.mesh: mesh file '" + mesh +
           "': the edge (0, 0, 0) - (0.01, 0.01, 0) belongs to more than two triangles (the "
           "surface is not a manifold)"},
      {"non-finite vertex", face,
       "v nan 0 0\n" + sheet_vertices().substr(sheet_vertices().find('\n') + 1) + sheet_faces(), "",
       "@: skin.face.mesh: mesh file '" + mesh + "': a vertex has a coordinate that is not finite"},
      {"region covering no vertex",
       [&] {
         json j = face_scene(dir / "mesh.obj");
         j["skin"]["face"]["parting_plane"]["point_m"] = {0, -1, 0};
         return j.dump();
       }(),
       sheet_vertices() + sheet_faces(), "",
       "@: skin.face.mesh: mesh file '" + mesh + "': the lower face region covers no vertex"},
      {"absurd frame count", chain("/duration_s", 1e6), "", "",
       "@: duration_s: duration_s * fps gives 2e+07 frames, more than the limit of 1e+07"},
      {"absurd grid", chain_with([](json& j) {
         j["skin"] = {{"grid", {{"nx", 100000}, {"ny", 100000}}}};
       }),
       "", "", "@: skin.grid: nx * ny = 10000000000 nodes exceeds the limit of 5000000"},
      {"bad override", chain_text, "", "--dt -1",
       "command line: --dt: must be a finite number > 0, got -1"},
  };
}

TEST_F(Robustness, EachBadInputExits2WithOneLineAndLeavesTheEarlierResult) {
  for (const BadInput& c : bad_inputs(dir_)) {
    SCOPED_TRACE(c.what);
    fs::remove(dir_ / "mesh.obj");
    if (!c.mesh_text.empty()) write_text("mesh.obj", c.mesh_text);
    const fs::path scene = write_text("scene.json", c.scene_text);
    earlier_result();
    const Outcome r = jawsim(run(scene, "--no-render " + c.flags));
    std::string expected = c.message;
    if (const auto at = expected.find('@'); at != std::string::npos)
      expected.replace(at, 1, scene.string());
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_EQ(r.err, "jawsim: " + expected + "\n");
    EXPECT_TRUE(earlier_result_intact());
    EXPECT_TRUE(no_staging_left());
  }
}

TEST_F(Robustness, ATraceThatWouldFillADiskIsRefusedBeforeTheRun) {
  json j = chain_scene();
  j["duration_s"] = 4e5;  // 2 nodes x 8e6 frames is fine; the grid below is not
  j["skin"] = {{"grid", {{"nx", 200}, {"ny", 200}, {"spacing_m", 0.001}, {"mass_kg", 1e-4}}}};
  j["fps"] = 20;
  const fs::path scene = write_scene("scene.json", j);
  earlier_result();
  const Outcome r = jawsim(run(scene, "--no-render"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "jawsim: " + scene.string() +
                       ": output.trace: a trace of 40000 nodes x 8000001 frames has 3.2e+11 rows "
                       "(about 25600 GB), more than the limit of 1e+09\n");
  EXPECT_TRUE(earlier_result_intact());
  // The same through the command line: --trace on a scene that does not trace.
  j["output"]["trace"] = false;
  write_scene("scene.json", j);
  const Outcome o = jawsim(run(scene, "--no-render --trace"));
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_EQ(o.err.rfind("jawsim: command line: --trace: a trace of 40000 nodes", 0), 0u) << o.err;
}

TEST_F(Robustness, OutputPathsThatCannotBeWritten) {
  const fs::path scene = write_scene("scene.json", chain_scene());
  write_text("file.txt", "x");
  struct Case {
    std::string out, message;
  };
  const std::vector<Case> cases = {
      {(dir_ / "file.txt").string(),
       "command line: --out: '" + (dir_ / "file.txt").string() + "' exists and is not a folder"},
      {(dir_ / "missing" / "out").string(), "command line: --out: parent folder '" +
                                                (dir_ / "missing").string() +
                                                "' of the output does not exist"},
      // Not writable even for root: /proc takes no new folders.
      {"/proc/jawsim_out", "command line: --out: cannot create a folder in '/proc': "},
  };
  for (const Case& c : cases) {
    const Outcome r = jawsim("run '" + scene.string() + "' --out '" + c.out + "'");
    EXPECT_EQ(r.exit_code, 2) << c.out;
    EXPECT_EQ(r.err.rfind("jawsim: " + c.message, 0), 0u) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
  EXPECT_EQ(read_file(dir_ / "file.txt"), "x");
}

TEST_F(Robustness, AnOversizedSceneFileIsRefusedWithoutReadingIt) {
  const fs::path scene = dir_ / "huge.json";
  { std::ofstream(scene) << "{}"; }
  fs::resize_file(scene, (256u << 20) + 1);  // sparse: nothing is written
  const Outcome r = jawsim(run(scene));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "jawsim: " + scene.string() +
                       ": the scene file has 256 MiB, more than the limit of 256 MiB\n");
}

// ---------------------------------------------------------------------------------
// Joint limits and motions.

TEST(JointLimits, FreeIsSpelledOutAndAMotionBeyondALimitIsAWarning) {
  json j = rig_scene();
  j["jaw"]["joint"]["lateral_mm"] = "free";
  j["jaw"]["motion"]["open_close"]["gape_deg"] = 50.0;  // the opening limit is 40 deg
  const jawsim::Scene s = jawsim::parse_scene(j.dump(), "s.json");
  EXPECT_TRUE(s.jaw->joint.limits[jawsim::kLateralShift].free());
  ASSERT_FALSE(s.warnings.empty());
  bool opening = false;
  for (const std::string& w : s.warnings) {
    if (w ==
        "s.json: jaw.motion: opening reaches 50 deg, beyond jaw.joint.opening_deg [-2, 40]: "
        "the joint stops it at 40 deg")
      opening = true;
  }
  EXPECT_TRUE(opening) << s.warnings.front();
  // The bundled scenes stay inside their limits: no warnings.
  for (const char* name : {"jaw_open_close.json", "jaw_chew.json", "eat.json", "chew.json"}) {
    const jawsim::Scene b = jawsim::load_scene(kAssets / "scenes" / name);
    EXPECT_TRUE(b.warnings.empty()) << name << ": " << b.warnings.front();
  }
  j["jaw"]["joint"]["lateral_mm"] = "loose";
  try {
    jawsim::parse_scene(j.dump(), "s.json");
    FAIL();
  } catch (const jawsim::InputError& e) {
    EXPECT_STREQ(e.what(), "s.json: jaw.joint.lateral_mm: expected [lower, upper] or \"free\"");
  }
}

TEST_F(Robustness, AWarningIsPrintedAndTheRunStillLands) {
  json j = rig_scene();
  j["jaw"]["motion"]["open_close"]["gape_deg"] = 50.0;
  j["duration_s"] = 0.2;
  const fs::path scene = write_scene("scene.json", j);
  const Outcome r = jawsim(run(scene, "--no-render"));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("jawsim: warning: " + scene.string() +
                       ": jaw.motion: opening reaches 50 deg, beyond jaw.joint.opening_deg"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(load_json(dir_ / "out" / "summary.json")["warnings"].empty());
}

// ---------------------------------------------------------------------------------
// Mesh checks on their own.

jawsim::MeshOrigin origin() {
  return {"s.json", "skin.face.mesh", "m.obj"};
}

std::string mesh_error(const std::function<void()>& check) {
  try {
    check();
  } catch (const jawsim::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MeshChecks, SheetPassesAndEachDefectIsNamed) {
  jawsim::SurfaceMesh m =
      jawsim::make_slit_sheet(5, 5, 0.04, 0.04, 0.0, 0.0, 0.0);  // no slit: a plain sheet
  EXPECT_EQ(mesh_error([&] { jawsim::check_triangles(m.vertices_W, m.triangles, origin()); }),
            "(no error)");
  EXPECT_EQ(mesh_error([&] { jawsim::check_manifold(m, origin()); }), "(no error)");
  jawsim::SurfaceMesh bad = m;
  bad.triangles.push_back({m.triangles[0][0], m.triangles[0][1], 0});
  bad.triangles.back()[2] = bad.triangles.back()[0];
  EXPECT_NE(mesh_error([&] {
              jawsim::check_triangles(bad.vertices_W, bad.triangles, origin());
            }).find("s.json: skin.face.mesh: mesh file 'm.obj': a triangle uses one vertex twice"),
            std::string::npos);
  bad = m;
  bad.triangles.push_back({0, 0, 0});
  bad.triangles.back() = {0, 1, static_cast<int>(bad.vertices_W.size())};
  EXPECT_EQ(mesh_error([&] { jawsim::check_triangles(bad.vertices_W, bad.triangles, origin()); }),
            "s.json: skin.face.mesh: mesh file 'm.obj': triangle " +
                std::to_string(m.triangles.size()) + " names a vertex that does not exist");
  bad = m;
  bad.vertices_W[3].y() = std::nan("");
  EXPECT_EQ(mesh_error([&] { jawsim::check_finite_vertices(bad.vertices_W, origin()); }),
            "s.json: skin.face.mesh: mesh file 'm.obj': a vertex has a coordinate that is not "
            "finite");
  bad = m;
  bad.triangles.push_back(m.triangles[0]);  // a third triangle on each of its edges' sides
  bad.triangles.push_back(m.triangles[0]);
  EXPECT_NE(mesh_error([&] {
              jawsim::check_manifold(bad, origin());
            }).find("belongs to more than two triangles (the surface is not a manifold)"),
            std::string::npos);
  // A sliver: area 1e-13 of the bounding box's squared diagonal is refused, 1e-9 is not.
  const double diag2 = 2.0 * 0.04 * 0.04;
  for (double share : {1e-13, 1e-9}) {
    const std::vector<jawsim::Vec3> v = {
        {0, 0, 0}, {0.04, 0, 0}, {0.02, 2.0 * share * diag2 / 0.04, 0}, {0, 0.04, 0}};
    const std::string e = mesh_error([&] {
      jawsim::check_triangles(v, {{0, 1, 2}, {0, 1, 3}}, origin());
    });
    EXPECT_EQ(e.find("zero area") != std::string::npos, share < 1e-12) << share << ": " << e;
  }
}

// ---------------------------------------------------------------------------------
// Caps on a run.

TEST_F(Robustness, TheWallTimeCapStopsALongRunWithItsSummary) {
  json j = chain_scene();
  j["duration_s"] = 1e4;  // hours of 1 us steps
  j["fps"] = 1;
  j["integrator"]["dt_s"] = 1e-6;
  j["output"]["trace"] = false;
  const fs::path scene = write_scene("scene.json", j);
  const Outcome r = jawsim(run(scene, "--max-wall-s 0.3"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const json s = load_json(dir_ / "out" / "summary.json");
  EXPECT_EQ(s["status"], "diverged");
  EXPECT_EQ(s["reason"].get<std::string>().rfind("wall-time limit of 0.3 s reached at t = ", 0), 0u)
      << s["reason"];
  EXPECT_LT(s["sim_time_s"].get<double>(), 1e4);
  EXPECT_GT(s["wall_time_s"].get<double>(), 0.3);
  // The scene key does the same.
  j["integrator"]["max_wall_s"] = 0.2;
  write_scene("scene.json", j);
  EXPECT_EQ(jawsim(run(scene)).exit_code, 3);
  EXPECT_EQ(load_json(dir_ / "out" / "summary.json")["reason"].get<std::string>().rfind(
                "wall-time limit of 0.2 s", 0),
            0u);
}

TEST_F(Robustness, TheStepCapStopsTheRunAtItsStepCount) {
  json j = chain_scene();
  j["integrator"]["max_steps"] = 123;
  const fs::path scene = write_scene("scene.json", j);
  const Outcome r = jawsim(run(scene));
  EXPECT_EQ(r.exit_code, 3);
  const json s = load_json(dir_ / "out" / "summary.json");
  EXPECT_EQ(s["status"], "diverged");
  EXPECT_EQ(s["steps_accepted"], 123);
  EXPECT_EQ(s["reason"], "step limit of 123 steps reached at t = 0.123 s");
}

// ---------------------------------------------------------------------------------
// Signals: the run is abandoned, the earlier result stays, nothing half-written.

class Interrupt : public Robustness, public ::testing::WithParamInterface<int> {};

/// Starts `jawsim run` on a chain scene of 1e4 s into dir_/out, its stderr to
/// dir_/stderr.txt, and returns its pid once the run is writing its staged folder.
pid_t spawn_long_run(const fs::path& dir) {
  json j = chain_scene();
  j["duration_s"] = 1e4;
  j["fps"] = 10;
  j["integrator"]["dt_s"] = 1e-6;
  const fs::path scene = dir / "long.json";
  std::ofstream(scene) << j.dump(2);
  const std::string out = (dir / "out").string(), err = (dir / "stderr.txt").string();
  std::vector<std::string> args = {JAWSIM_BINARY, "run", scene.string(), "--out", out};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, 1, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, JAWSIM_BINARY, &files, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&files);
  // Wait until the run is writing its staged folder (the trace is open).
  bool staging = false;
  for (int k = 0; k < 400 && !staging; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    for (const auto& e : fs::directory_iterator(dir)) {
      staging = staging || e.path().filename().string().rfind(".out.staging-", 0) == 0;
    }
  }
  EXPECT_TRUE(staging);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  return pid;
}

TEST_P(Interrupt, StopsTheRunAndLeavesTheEarlierResult) {
  const int signal_number = GetParam();
  earlier_result();
  const std::string out = (dir_ / "out").string(), err = (dir_ / "stderr.txt").string();
  const pid_t pid = spawn_long_run(dir_);
  ASSERT_EQ(::kill(pid, signal_number), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 128 + signal_number);
  const std::string name = signal_number == SIGINT ? "SIGINT" : "SIGTERM";
  EXPECT_EQ(read_file(err), "jawsim: " + name + ": stopped, nothing written to " + out + "\n");
  EXPECT_TRUE(earlier_result_intact());
  EXPECT_TRUE(no_staging_left());
}

// SIGKILL cannot be caught: the killed run's staging folder stays until the next run into
// the same DIR removes it (and only it: a staging folder of a live process stays).
TEST_F(Robustness, TheNextRunRemovesTheStagingFolderOfAKilledRun) {
  const pid_t pid = spawn_long_run(dir_);
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  fs::path left;
  for (const auto& e : fs::directory_iterator(dir_)) {
    if (e.path().filename().string().rfind(".out.staging-" + std::to_string(pid) + "-", 0) == 0) {
      left = e.path();
    }
  }
  ASSERT_FALSE(left.empty()) << "the killed run left no staging folder";
  const fs::path alive = dir_ / (".out.staging-" + std::to_string(::getpid()) + "-7");
  fs::create_directory(alive);

  const fs::path scene = write_scene("scene.json", chain_scene());
  const Outcome r = jawsim("run '" + scene.string() + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "jawsim: removed '" + left.string() + "', left by process " +
                       std::to_string(pid) + " that ended unfinished\n");
  EXPECT_FALSE(fs::exists(left));
  EXPECT_TRUE(fs::is_directory(alive)) << "a live process's staging folder was removed";
  EXPECT_TRUE(fs::exists(dir_ / "out" / "summary.json"));
}

// A full disk: every write says why it failed, as strerror gives it.
TEST(OutputFile, AFailedWriteNamesTheFileAndTheReason) {
  try {
    jawsim::write_text_file("/dev/full", std::string(100000, 'x'));
    FAIL() << "writing to /dev/full succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "error writing /dev/full: No space left on device");
  }
  try {
    jawsim::OutputFile f("/nonexistent-folder/f.csv");
    FAIL() << "created a file in a folder that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "cannot create /nonexistent-folder/f.csv: No such file or directory");
  }
}

// The same through the binary on a real full file system: a 32 KiB tmpfs in a private
// mount namespace (needs root, as CI has; skipped with the reason elsewhere).
TEST_F(Robustness, AFullDiskEndsTheRunWithTheReasonAndExit1) {
  if (std::system("unshare --mount true >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no private mount namespace here (needs root): /dev/full test only";
  }
  json j = chain_scene();
  j["fps"] = 2000;  // a trace of 2002 rows, far more than 32 KiB
  const fs::path scene = write_scene("scene.json", j);
  const fs::path disk = dir_ / "disk";
  fs::create_directory(disk);
  const fs::path o = dir_ / "o.txt", e = dir_ / "e.txt";
  const std::string cmd = "unshare --mount sh -c \"mount -t tmpfs -o size=32k tmpfs '" +
                          disk.string() + "' && '" + JAWSIM_BINARY + "' run '" + scene.string() +
                          "' --out '" + (disk / "out").string() + "'\" >'" + o.string() + "' 2>'" +
                          e.string() + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  const std::string err = read_file(e);
  EXPECT_NE(err.find("error writing " + disk.string() + "/.out.staging-"), std::string::npos)
      << err;
  EXPECT_NE(err.find("/trace.csv: No space left on device"), std::string::npos) << err;
  EXPECT_EQ(lines(err), 1) << err;
}

INSTANTIATE_TEST_SUITE_P(Signals, Interrupt, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& p) {
                           return std::string(p.param == SIGINT ? "SIGINT" : "SIGTERM");
                         });

TEST_F(Robustness, AStopRequestInsideTheLibraryThrowsAndCommitsNothing) {
  jawsim::Scene s = jawsim::parse_scene(chain_scene().dump(), "s.json");
  earlier_result();
  jawsim::request_stop(SIGTERM);
  try {
    jawsim::run_scene(s, dir_ / "out");
    ADD_FAILURE() << "run_scene returned";
  } catch (const jawsim::Interrupted& e) {
    EXPECT_EQ(e.signal_number(), SIGTERM);
  }
  jawsim::clear_stop_request();
  EXPECT_TRUE(earlier_result_intact());
  EXPECT_TRUE(no_staging_left());
  // Cleared, the same run lands.
  jawsim::run_scene(s, dir_ / "out");
  EXPECT_EQ(load_json(dir_ / "out" / "summary.json")["status"], "ok");
}

// ---------------------------------------------------------------------------------
// Determinism: the same scene twice gives the same bytes, wall times aside.

json without_wall_times(json s) {
  s.erase("wall_time_s");
  if (s.contains("render")) s["render"].erase("ms_per_frame");
  return s;
}

TEST_F(Robustness, TheSameSceneTwiceGivesByteIdenticalResults) {
  json face = load_json(kAssets / "scenes" / "eat.json");
  face["jaw"].erase("meshes");
  face["skin"]["face"] = jawsim::testing::former_eat_face();  // the face's keys, not the head's
  face["skin"]["face"]["mesh"] = (kAssets / "meshes" / "face_coarse.glb").string();
  face["duration_s"] = 0.5;  // through the start of the opening
  face["output"]["trace"] = true;
  face["output"]["render"] = false;
  json adaptive = chain_scene();
  adaptive["integrator"]["adaptive"] = true;
  for (const json& j : {chain_scene(), adaptive, face}) {
    const fs::path scene = write_scene("scene.json", j);
    std::string summary[2], trace[2], jaw[2];
    for (int k = 0; k < 2; ++k) {
      const fs::path out = dir_ / ("run" + std::to_string(k));
      ASSERT_EQ(jawsim("run '" + scene.string() + "' --out '" + out.string() + "'").exit_code, 0);
      summary[k] = without_wall_times(load_json(out / "summary.json")).dump();
      trace[k] = read_file(out / "trace.csv");
      jaw[k] = read_file(out / "jaw.csv");
    }
    EXPECT_EQ(summary[0], summary[1]);
    EXPECT_GT(trace[0].size(), 100u);
    EXPECT_TRUE(trace[0] == trace[1]) << "trace.csv differs";
    EXPECT_TRUE(jaw[0] == jaw[1]) << "jaw.csv differs";
  }
}

}  // namespace
