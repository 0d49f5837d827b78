// glTF export and the viewer (issue 17): the GLB read back against what was written
// (analytic scenes, then an eat.json run against trace.csv, skin_initial.obj and
// bodies.csv), the Khronos glTF-Validator on the exported files, `jawsim export DIR`
// and its refusals, and viewer.html in headless Chromium.

#include "cli_support.hpp"

#include "jawsim/export/export_recorder.hpp"
#include "jawsim/export/export_scene.hpp"
#include "jawsim/export/glb_reader.hpp"
#include "jawsim/export/gltf_writer.hpp"
#include "jawsim/export/run_folder.hpp"
#include "jawsim/export/viewer_page.hpp"
#include "jawsim/face/lip_field.hpp"
#include "jawsim/mesh/triangle_mesh.hpp"
#include "jawsim/render/png_io.hpp"
#include "jawsim/run/runner.hpp"
#include "jawsim/scene/scene.hpp"

#include "former_eat_integrator.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace jawsim {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::CliTest;
using testing::Outcome;

json doc_of(const GlbFile& f) {
  return json::parse(f.json);
}

/// Node index by name.
int node_named(const json& doc, const std::string& name) {
  for (size_t i = 0; i < doc["nodes"].size(); ++i)
    if (doc["nodes"][i]["name"] == name) return static_cast<int>(i);
  return -1;
}

/// The animation sampler driving (node, path), or null.
const json* sampler_for(const json& doc, int node, const std::string& path) {
  const json& a = doc["animations"][0];
  for (const json& c : a["channels"])
    if (c["target"]["node"] == node && c["target"]["path"] == path)
      return &a["samplers"][c["sampler"].get<int>()];
  return nullptr;
}

/// A deforming mesh's positions at frame k, read back: base + target k-1.
std::vector<float> skin_at(const GlbFile& f, int node, int k) {
  const json doc = doc_of(f);
  const json& prim = doc["meshes"][doc["nodes"][node]["mesh"].get<int>()]["primitives"][0];
  std::vector<float> x = accessor_floats(f, prim["attributes"]["POSITION"]);
  if (k > 0) {
    const std::vector<float> d = accessor_floats(f, prim["targets"][k - 1]["POSITION"]);
    for (size_t i = 0; i < x.size(); ++i) x[i] += d[i];
  }
  return x;
}

// --- the writer on scenes whose answer is known ------------------------------------

/// A unit right tetrahedron's four faces, stretched along y by 1 + k/10 at frame k, and
/// a triangle on a body turning about z by 30 deg per frame and moving along x.
ExportScene analytic_scene(int frames) {
  ExportScene s;
  s.title = "analytic";
  DeformingMesh m;
  m.name = "skin";
  m.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  RigidPart p;
  p.name = "mandible";
  p.p_B = {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0)};
  p.triangles = {{0, 1, 2}};
  for (int k = 0; k < frames; ++k) {
    s.t_s.push_back(k / 30.0);
    const float sy = 1.0f + 0.1f * k;
    Eigen::VectorXf x(12);
    x << 0, 0, 0, 1, 0, 0, 0, sy, 0, 0, 0, 1;
    m.x_W.push_back(x);
    Iso3 X = Iso3::Identity();
    X.linear() = Eigen::AngleAxisd(k * M_PI / 6.0, Vec3::UnitZ()).toRotationMatrix();
    X.translation() = Vec3(0.01 * k, 0, 0);
    p.X_WB.push_back(X);
  }
  s.deforming.push_back(m);
  s.rigid.push_back(p);
  return s;
}

TEST(GltfWriter, MorphTargetsGiveEveryFrameAndOneHotWeightsAtFrameTimes) {
  const ExportScene s = analytic_scene(4);
  const GlbFile f = parse_glb(write_glb(s), "analytic");
  const json doc = doc_of(f);
  ASSERT_EQ(doc["asset"]["version"], "2.0");
  const int skin = node_named(doc, "skin");
  ASSERT_GE(skin, 0);
  for (int k = 0; k < 4; ++k) {
    const std::vector<float> x = skin_at(f, skin, k);
    for (int i = 0; i < 12; ++i) EXPECT_FLOAT_EQ(x[i], s.deforming[0].x_W[k][i]) << k << " " << i;
  }
  const json* w = sampler_for(doc, skin, "weights");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ((*w)["interpolation"], "LINEAR");
  const std::vector<float> t = accessor_floats(f, (*w)["input"]);
  const std::vector<float> weights = accessor_floats(f, (*w)["output"]);
  ASSERT_EQ(t.size(), 4u);
  ASSERT_EQ(weights.size(), 4u * 3u);  // keys x targets
  for (int k = 0; k < 4; ++k) {
    EXPECT_FLOAT_EQ(t[k], static_cast<float>(k / 30.0));
    for (int j = 0; j < 3; ++j) EXPECT_EQ(weights[k * 3 + j], k > 0 && j == k - 1 ? 1.0f : 0.0f);
  }
}

TEST(GltfWriter, NormalsAreUnitAndFollowTheStretchedFace) {
  const ExportScene s = analytic_scene(3);
  const GlbFile f = parse_glb(write_glb(s), "analytic");
  const json doc = doc_of(f);
  const json& prim = doc["meshes"][0]["primitives"][0];
  const std::vector<float> n0 = accessor_floats(f, prim["attributes"]["NORMAL"]);
  const std::vector<float> d2 = accessor_floats(f, prim["targets"][1]["NORMAL"]);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(Eigen::Vector3f(n0[3 * i], n0[3 * i + 1], n0[3 * i + 2]).norm(), 1.0f, 1e-6f);
  }
  // Vertex 0 (the origin) lies on the faces z = 0, y = 0 and x = 0, whose area vectors
  // (cross products of the edges) at frame 2 (sy = 1.2) are (0, 0, -sy), (0, -1, 0) and
  // (-sy, 0, 0): the area-weighted normal is their normalised sum, and it differs from
  // frame 0's (sy = 1).
  const Eigen::Vector3d expect = Eigen::Vector3d(-1.2, -1.0, -1.2).normalized();
  const Eigen::Vector3f got(n0[0] + d2[0], n0[1] + d2[1], n0[2] + d2[2]);
  EXPECT_NEAR((got.cast<double>() - expect).norm(), 0.0, 1e-6);
  EXPECT_GT((Eigen::Vector3d(-1, -1, -1).normalized() - expect).norm(), 1e-2);
}

TEST(GltfWriter, BodyNodesCarryTheirPosesAsTranslationAndRotation) {
  const ExportScene s = analytic_scene(5);
  const GlbFile f = parse_glb(write_glb(s), "analytic");
  const json doc = doc_of(f);
  const int node = node_named(doc, "mandible");
  const json* tr = sampler_for(doc, node, "translation");
  const json* rot = sampler_for(doc, node, "rotation");
  ASSERT_TRUE(tr && rot);
  const std::vector<float> t = accessor_floats(f, (*tr)["output"]);
  const std::vector<float> q = accessor_floats(f, (*rot)["output"]);
  for (int k = 0; k < 5; ++k) {
    EXPECT_FLOAT_EQ(t[3 * k], static_cast<float>(0.01 * k));
    // Rotation about z by k * 30 deg: (x, y, z, w) = (0, 0, sin, cos) of half the
    // angle, in one hemisphere with the previous key.
    const double half = k * M_PI / 12.0;
    EXPECT_NEAR(q[4 * k + 2], std::sin(half), 1e-7);
    EXPECT_NEAR(q[4 * k + 3], std::cos(half), 1e-7);
  }
}

TEST(GltfWriter, AStaticPartGetsNoChannelAndOneFrameNoAnimation) {
  ExportScene s = analytic_scene(1);
  const json one = doc_of(parse_glb(write_glb(s), "one"));
  EXPECT_FALSE(one.contains("animations"));
  EXPECT_FALSE(one["meshes"][0]["primitives"][0].contains("targets"));
  s = analytic_scene(3);
  for (Iso3& X : s.rigid[0].X_WB) X = Iso3::Identity();
  const json still = doc_of(parse_glb(write_glb(s), "still"));
  EXPECT_EQ(sampler_for(still, node_named(still, "mandible"), "rotation"), nullptr);
  EXPECT_NE(sampler_for(still, node_named(still, "skin"), "weights"), nullptr);
}

TEST(GltfWriter, InconsistentScenesAreRefusedByName) {
  ExportScene s = analytic_scene(3);
  s.deforming[0].x_W.pop_back();
  EXPECT_THROW(
      {
        try {
          write_glb(s);
        } catch (const std::invalid_argument& e) {
          EXPECT_STREQ(e.what(), "export: skin: 2 frames of positions, expected 3");
          throw;
        }
      },
      std::invalid_argument);
  s = analytic_scene(3);
  s.rigid[0].triangles[0][2] = 7;
  try {
    write_glb(s);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "export: mandible: triangle index 7 out of range (3 vertices)");
  }
  s = analytic_scene(3);
  s.t_s[2] = s.t_s[1];
  try {
    write_glb(s);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "export: frame times do not increase at frame 2");
  }
  s = analytic_scene(3);
  const int n = static_cast<int>(s.deforming[0].x_W.front().size() / 3);
  s.deforming[0].lip_field.assign(static_cast<size_t>(n - 1), 0.5f);
  try {
    write_glb(s);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "export: skin: " + std::to_string(n - 1) +
                                         " lip field values, expected " + std::to_string(n));
  }
  s.deforming[0].lip_field.assign(static_cast<size_t>(n), std::nanf(""));
  try {
    write_glb(s);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "export: skin: a lip field value is not finite");
  }
}

// A skin's lip field goes out as the application attribute _LIP_FIELD, value for value,
// with the lip colour and the blend's edges in the mesh's extras for the viewer page.
TEST(GltfWriter, TheLipFieldIsAVertexAttributeWithItsColour) {
  ExportScene s = analytic_scene(2);
  const int n = static_cast<int>(s.deforming[0].x_W.front().size() / 3);
  for (int i = 0; i < n; ++i) s.deforming[0].lip_field.push_back(0.25f * static_cast<float>(i));
  const GlbFile f = parse_glb(write_glb(s), "lips");
  const json doc = doc_of(f);
  const json& mesh = doc["meshes"][0];
  ASSERT_TRUE(mesh["primitives"][0]["attributes"].contains("_LIP_FIELD"));
  const std::vector<float> q =
      accessor_floats(f, mesh["primitives"][0]["attributes"]["_LIP_FIELD"]);
  EXPECT_EQ(q, s.deforming[0].lip_field);
  EXPECT_EQ(mesh["extras"]["lip_rgb"].size(), 3u);
  EXPECT_DOUBLE_EQ(mesh["extras"]["lip_edges"][1].get<double>(), kLipEdges[1]);
  EXPECT_EQ(mesh["extras"]["targetNames"].size(), 1u);  // the morph targets' names stay
}

TEST(GlbReader, RefusesWhatIsNotAGlb) {
  std::vector<std::uint8_t> bytes = write_glb(analytic_scene(2));
  bytes[0] = 'x';
  try {
    parse_glb(bytes, "f.glb");
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "f.glb: not a binary glTF file (magic is not 'glTF')");
  }
  bytes = write_glb(analytic_scene(2));
  bytes.pop_back();
  EXPECT_THROW(parse_glb(bytes, "f.glb"), std::runtime_error);
}

TEST(ViewerPage, Base64MatchesRfc4648) {
  auto b = [](const std::string& s) {
    return base64(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
  };
  EXPECT_EQ(b(""), "");
  EXPECT_EQ(b("f"), "Zg==");
  EXPECT_EQ(b("fo"), "Zm8=");
  EXPECT_EQ(b("foo"), "Zm9v");
  EXPECT_EQ(b("foob"), "Zm9vYg==");
  EXPECT_EQ(b("fooba"), "Zm9vYmE=");
  EXPECT_EQ(b("foobar"), "Zm9vYmFy");
}

TEST(ViewerPage, CarriesTheModelAndThreeJsInsideThePage) {
  const ExportScene s = analytic_scene(3);
  const std::vector<std::uint8_t> glb = write_glb(s);
  const std::string page = viewer_html(s, glb, viewer_asset_dir());
  EXPECT_NE(page.find(base64(glb.data(), glb.size())), std::string::npos);
  EXPECT_NE(page.find("\"three\":\"data:text/javascript;base64,"), std::string::npos);
  EXPECT_EQ(page.find("@@"), std::string::npos);
  // Nothing is fetched: no http(s) URL outside the inlined modules' comments.
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);
  EXPECT_EQ(page.find("cdn"), std::string::npos);
}

TEST(ViewerPage, MissingAssetsNameTheFile) {
  try {
    viewer_html(analytic_scene(2), {}, "/nonexistent/viewer");
    ADD_FAILURE() << "no throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/viewer/viewer.html"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("tools/install_deps.sh"), std::string::npos);
  }
}

// --- an eat.json run: the file against the run's own outputs -------------------------

/// Runs a shell command, returns its exit code and stdout (stderr merged).
Outcome shell(const std::string& cmd) {
  Outcome r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

/// eat.json's first second at 10 fps (the mouth opens from 0.3 s to 1.0 s) on the
/// coarse face mesh (845 nodes, about 1 s of CPU), traced, with --gltf. Run once per
/// build of this binary and shared by the tests of all its processes (ctest runs each
/// test in its own): the folder's name carries the modification times and sizes of this
/// binary, jawsim and the staged viewer page, and run_scene moves a complete folder into
/// place atomically.
const std::string kBundledMeshes = std::string(JAWSIM_SOURCE_ASSETS) + "/meshes/";

/// eat.json with its jaw meshes named by absolute path, so that it runs from anywhere.
json eat_json_with_bundled_meshes() {
  json j = testing::load_json(std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/eat.json");
  for (auto& [name, file] : j["jaw"]["meshes"].items())
    file = kBundledMeshes + fs::path(file.get<std::string>()).filename().string();
  return j;
}

const fs::path& eat_run() {
  static const fs::path dir = [] {
    // Keyed by this binary, the jawsim binary and the staged viewer page: a change to
    // any of them (the page alone is restaged without relinking either) is a new run.
    auto stamp = [](const std::string& path) {
      struct stat st {};
      ::stat(path.c_str(), &st);
      return std::to_string(st.st_mtime) + "_" + std::to_string(st.st_size);
    };
    const fs::path build = fs::path(JAWSIM_BINARY).parent_path().parent_path();
    // In the build tree (build/test_tmp), so it goes with it; older builds' runs go now.
    const fs::path tmp = build / "test_tmp";
    const std::string key = stamp("/proc/self/exe") + "_" + stamp(JAWSIM_BINARY) + "_" +
                            stamp((build / "share/jawsim/viewer/viewer.html").string());
    const fs::path d = tmp / ("export_eat_" + key);
    if (fs::exists(d / kAnimationGlb)) return d;
    fs::create_directories(tmp);
    for (const auto& e : fs::directory_iterator(tmp)) {
      const std::string name = e.path().filename().string();
      std::error_code ec;
      if (name.rfind("export_eat_", 0) == 0 && name.find(key) == std::string::npos)
        fs::remove_all(e.path(), ec);
    }
    json j = eat_json_with_bundled_meshes();
    j["skin"]["face"] = testing::former_eat_face();  // the face's keys, not the head's
    j["skin"]["face"]["mesh"] = kBundledMeshes + "face_coarse.glb";
    j["skin"]["face"]["eyes"] = kBundledMeshes + "eyes.obj";  // skull-fixed eyeballs (issue 15)
    const fs::path scene_file =
        tmp / ("jawsim_test_export_eat_" + key + "_" + std::to_string(::getpid()) + ".json");
    std::ofstream(scene_file) << j.dump();
    Scene scene = load_scene(scene_file.string());
    fs::remove(scene_file);
    Overrides o;
    o.duration_s = 1.0;
    o.fps = 10;
    o.trace = true;
    o.gltf = true;
    o.no_render = true;
    apply_overrides(scene, o);
    run_scene(scene, d);
    return d;
  }();
  return dir;
}

/// trace.csv as frames of positions.
std::vector<std::vector<double>> trace_frames(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> frames;
  while (std::getline(in, line)) {
    double t, x, y, z;
    int node;
    if (std::sscanf(line.c_str(), "%lf,%d,%lf,%lf,%lf", &t, &node, &x, &y, &z) != 5) continue;
    if (node == 0) frames.emplace_back();
    frames.back().insert(frames.back().end(), {x, y, z});
  }
  return frames;
}

/// Single precision of a coordinate: a few ulps of the largest |x| (base + delta rounds
/// twice).
double float_tolerance(const std::vector<double>& x) {
  double m = 0.0;
  for (double v : x) m = std::max(m, std::abs(v));
  return 4.0 * FLT_EPSILON * m;
}

TEST(EatExport, SkinAtFramesEqualsTraceAndSkinInitialToFloatPrecision) {
  const GlbFile f = read_glb(eat_run() / kAnimationGlb);
  const json doc = doc_of(f);
  const auto trace = trace_frames(eat_run() / "trace.csv");
  ASSERT_EQ(trace.size(), 11u);
  const int skin = node_named(doc, "skin");
  ASSERT_GE(skin, 0);
  for (int k : {0, 4, 7, 10}) {
    const std::vector<float> x = skin_at(f, skin, k);
    ASSERT_EQ(x.size(), trace[k].size());
    const double tol = float_tolerance(trace[k]);
    double worst = 0.0;
    for (size_t i = 0; i < x.size(); ++i) worst = std::max(worst, std::abs(x[i] - trace[k][i]));
    EXPECT_LE(worst, tol) << "frame " << k;
  }
  // Frame 0 is skin_initial.obj (written with 9 significant digits).
  std::ifstream obj(eat_run() / "skin_initial.obj");
  const std::vector<float> x0 = skin_at(f, skin, 0);
  size_t i = 0;
  for (std::string line; std::getline(obj, line);) {
    double v[3];
    if (std::sscanf(line.c_str(), "v %lf %lf %lf", &v[0], &v[1], &v[2]) != 3) continue;
    for (double c : v) EXPECT_NEAR(x0[i++], c, float_tolerance(trace[0])) << "vertex " << i / 3;
  }
  EXPECT_EQ(i, x0.size());
  // The mouth opens: frame 10's lower lip is far from frame 0's (a check that could fail
  // if the targets were all zero).
  const std::vector<float> x10 = skin_at(f, skin, 10);
  double moved = 0.0;
  for (size_t j = 0; j < x0.size(); ++j) moved = std::max(moved, double(std::abs(x10[j] - x0[j])));
  EXPECT_GT(moved, 0.01);  // m
}

TEST(EatExport, FrameTimesAreKOverFps) {
  const GlbFile f = read_glb(eat_run() / kAnimationGlb);
  const json doc = doc_of(f);
  const json* w = sampler_for(doc, node_named(doc, "skin"), "weights");
  ASSERT_NE(w, nullptr);
  const std::vector<float> t = accessor_floats(f, (*w)["input"]);
  ASSERT_EQ(t.size(), 11u);
  for (int k = 0; k < 11; ++k) EXPECT_EQ(t[k], static_cast<float>(k / 10.0));
}

TEST(EatExport, MandibleAndLowerTeethFollowBodiesCsvAndTheSkullStays) {
  const GlbFile f = read_glb(eat_run() / kAnimationGlb);
  const json doc = doc_of(f);
  std::ifstream csv(eat_run() / kBodiesCsv);
  std::string line;
  std::getline(csv, line);
  std::vector<std::array<double, 7>> mandible;
  while (std::getline(csv, line)) {
    char body[32];
    std::array<double, 7> v{};
    double t;
    if (std::sscanf(line.c_str(), "%lf,%31[a-z],%lf,%lf,%lf,%lf,%lf,%lf,%lf", &t, body, &v[0],
                    &v[1], &v[2], &v[3], &v[4], &v[5], &v[6]) == 9 &&
        std::string(body) == "mandible")
      mandible.push_back(v);
  }
  ASSERT_EQ(mandible.size(), 11u);
  for (const char* name : {"mandible", "lower_teeth"}) {
    const int node = node_named(doc, name);
    ASSERT_GE(node, 0) << name;
    const std::vector<float> tr =
        accessor_floats(f, (*sampler_for(doc, node, "translation"))["output"]);
    const std::vector<float> q =
        accessor_floats(f, (*sampler_for(doc, node, "rotation"))["output"]);
    for (int k = 0; k < 11; ++k) {
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(tr[3 * k + c], mandible[k][c], 1e-7) << name << k;
      // glTF stores (x, y, z, w); q and -q are the same rotation.
      const Eigen::Quaterniond a(q[4 * k + 3], q[4 * k], q[4 * k + 1], q[4 * k + 2]);
      const Eigen::Quaterniond b(mandible[k][3], mandible[k][4], mandible[k][5], mandible[k][6]);
      EXPECT_NEAR(std::abs(a.dot(b)), 1.0, 1e-6) << name << k;
    }
  }
  // The jaw opened by about 38 deg x (1 - ...) at 1 s: the last rotation is far from identity.
  const std::vector<float> q =
      accessor_floats(f, (*sampler_for(doc, node_named(doc, "mandible"), "rotation"))["output"]);
  EXPECT_GT(2.0 * std::acos(std::min(1.0f, std::abs(q[4 * 10 + 3]))) * 180.0 / M_PI, 20.0);
  EXPECT_EQ(sampler_for(doc, node_named(doc, "skull"), "rotation"), nullptr);
  EXPECT_EQ(sampler_for(doc, node_named(doc, "upper_teeth"), "translation"), nullptr);
}

/// The eye nodes of an export: every object of eyes.obj a node of group "eyes" with no
/// animation channel (skull-fixed; the skull does not move), a wet material (roughness
/// at most 0.2, the bones' 0.7) and exactly eyes.obj's vertices; pupils darker than
/// irises, irises darker than the sclera, the caruncles pink.
void expect_skull_fixed_eyes(const GlbFile& f) {
  const json doc = doc_of(f);
  const std::vector<TriangleMesh> eyes =
      load_mesh_objects(fs::path(JAWSIM_SOURCE_ASSETS) / "meshes" / "eyes.obj", "test", "eyes");
  ASSERT_EQ(eyes.size(), 8u);  // pupil, iris, sclera, caruncle per eye
  std::map<std::string, double> luminance;
  std::map<std::string, json> rgba_of;
  for (const TriangleMesh& eye : eyes) {
    const int node = node_named(doc, eye.name);
    ASSERT_GE(node, 0) << eye.name;
    EXPECT_EQ(doc["nodes"][node]["extras"]["group"], "eyes") << eye.name;
    EXPECT_EQ(sampler_for(doc, node, "translation"), nullptr) << eye.name;
    EXPECT_EQ(sampler_for(doc, node, "rotation"), nullptr) << eye.name;
    const json& prim = doc["meshes"][doc["nodes"][node]["mesh"].get<int>()]["primitives"][0];
    const json& mat = doc["materials"][prim["material"].get<int>()]["pbrMetallicRoughness"];
    EXPECT_LE(mat["roughnessFactor"].get<double>(), 0.2) << eye.name;
    const std::vector<float> x = accessor_floats(f, prim["attributes"]["POSITION"]);
    ASSERT_EQ(x.size(), 3 * eye.vertices.size()) << eye.name;
    double worst = 0.0;
    for (size_t i = 0; i < eye.vertices.size(); ++i)
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(x[3 * i + c] - eye.vertices[i][c]));
    EXPECT_LE(worst, 1e-7) << eye.name;  // float32 of positions already float32 in assimp
    const json& rgba = mat["baseColorFactor"];
    luminance[eye.name] = rgba[0].get<double>() + rgba[1].get<double>() + rgba[2].get<double>();
    rgba_of[eye.name] = rgba;
  }
  for (const char* side : {"R", "L"}) {
    const std::string e = std::string("eye_") + side + "_";
    EXPECT_LT(luminance[e + "pupil"], luminance[e + "iris"]) << side;
    EXPECT_LT(luminance[e + "iris"], luminance[e + "sclera"]) << side;
    // the caruncle pink: red well above green and blue, as the renderer paints it
    const json& c = rgba_of[e + "caruncle"];
    ASSERT_TRUE(c.is_array()) << side;
    EXPECT_GT(c[0].get<double>(), c[1].get<double>() + 0.2) << side;
    EXPECT_GT(c[0].get<double>(), c[2].get<double>() + 0.2) << side;
  }
}

TEST(EatExport, TheEyesAreSkullFixedNodesWithAWetMaterial) {
  expect_skull_fixed_eyes(read_glb(eat_run() / kAnimationGlb));
}

std::string validator_command(const fs::path& file) {
  return "node '" JAWSIM_SOURCE_DIR "/tools/web/validate_gltf.mjs' '" + file.string() + "'";
}

TEST(EatExport, TheKhronosValidatorFindsNoErrorAndNoWarning) {
  const Outcome r = shell(validator_command(eat_run() / kAnimationGlb));
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find(": 0 errors, 0 warnings"), std::string::npos) << r.out;
  std::printf("%s", r.out.c_str());  // the report line, for the log
}

class ExportCli : public CliTest {
 protected:
  /// A copy of the eat run's folder without its animation.glb and viewer.html.
  fs::path copy_of_eat_run() {
    const fs::path d = dir_ / "run";
    fs::create_directories(d);
    for (const auto& e : fs::directory_iterator(eat_run())) {
      const std::string name = e.path().filename().string();
      if (name != kAnimationGlb && name != kViewerHtml) fs::copy_file(e.path(), d / name);
    }
    return d;
  }
};

TEST_F(ExportCli, ExportOfAFolderWritesTheRunsAnimationAgain) {
  const fs::path d = copy_of_eat_run();
  const Outcome r = jawsim("export '" + d.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("animation.glb"), std::string::npos);
  const GlbFile a = read_glb(eat_run() / kAnimationGlb), b = read_glb(d / kAnimationGlb);
  EXPECT_EQ(a.bin.size(), b.bin.size());
  const json da = doc_of(a), db = doc_of(b);
  for (int k : {0, 5, 10})
    EXPECT_EQ(skin_at(a, node_named(da, "skin"), k), skin_at(b, node_named(db, "skin"), k)) << k;
  EXPECT_TRUE(fs::file_size(d / kViewerHtml) > fs::file_size(d / kAnimationGlb));
  expect_skull_fixed_eyes(b);  // from bodies.obj's eye objects
  const Outcome v = shell(validator_command(d / kAnimationGlb));
  EXPECT_EQ(v.exit_code, 0) << v.out;
}

TEST_F(ExportCli, AFolderMissingAFileIsRefusedNamingIt) {
  for (const char* file : {"trace.csv", "bodies.csv", "bodies.obj", "jaw.csv"}) {
    const fs::path d = copy_of_eat_run();
    fs::remove(d / file);
    const Outcome r = jawsim("export '" + d.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find((d / file).string() + ": missing or unreadable"), std::string::npos)
        << r.err;
    EXPECT_FALSE(fs::exists(d / kAnimationGlb));
    fs::remove_all(d);
  }
}

TEST_F(ExportCli, MalformedFilesAreRefusedNamingFileAndLine) {
  const fs::path d = copy_of_eat_run();
  // An earlier export stays whole when a later one is refused.
  ASSERT_EQ(jawsim("export '" + d.string() + "'").exit_code, 0);
  const auto before = fs::file_size(d / kAnimationGlb);
  std::string trace = testing::read_file(d / "trace.csv");
  const size_t third = trace.find('\n', trace.find('\n', trace.find('\n') + 1) + 1);
  std::string bad = trace;
  bad.replace(trace.find('\n') + 1, third - trace.find('\n') - 1, "0,0,0.1,oops,0.2\n0,1,0,0,0");
  std::ofstream(d / "trace.csv", std::ios::binary) << bad;
  Outcome r = jawsim("export '" + d.string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err,
            "jawsim: " + (d / "trace.csv").string() + ": line 2: 'oops' is not a finite number\n");
  EXPECT_EQ(fs::file_size(d / kAnimationGlb), before);
  std::ofstream(d / "trace.csv", std::ios::binary) << "t,node,x\n";
  r = jawsim("export '" + d.string() + "'");
  EXPECT_EQ(r.err, "jawsim: " + (d / "trace.csv").string() +
                       ": line 1: header is 't,node,x', expected 't,node,x,y,z'\n");
  r = jawsim("export '" + (d / "nowhere").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "jawsim: " + (d / "nowhere").string() +
                       ": not a folder (expected the output folder of a jawsim run)\n");
}

TEST_F(ExportCli, AnInlineLatticeIsExportedAsValidPoints) {
  json scene = testing::chain_scene();
  scene["output"]["gltf"] = true;
  const fs::path p = write_scene("chain.json", scene);
  const Outcome r = jawsim("run '" + p.string() + "' --out '" + (dir_ / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const GlbFile f = read_glb(dir_ / "out" / kAnimationGlb);
  const json doc = doc_of(f);
  EXPECT_EQ(doc["meshes"][0]["primitives"][0]["mode"], 0);  // POINTS
  const auto trace = trace_frames(dir_ / "out" / "trace.csv");
  const std::vector<float> x = skin_at(f, 0, 10);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], trace[10][i], float_tolerance(trace[10]));
  const Outcome v = shell(validator_command(dir_ / "out" / kAnimationGlb));
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_EQ(testing::load_json(dir_ / "out" / "summary.json")["gltf"]["bytes"],
            fs::file_size(dir_ / "out" / kAnimationGlb));
}

TEST_F(ExportCli, AStoppedRunStillExportsTheFramesItReached) {
  json scene = testing::chain_scene();
  scene["integrator"]["max_steps"] = 123;  // stops at t = 0.123 s: frames 0, 1, 2 at 20 fps
  const fs::path p = write_scene("chain.json", scene);
  const Outcome r =
      jawsim("run '" + p.string() + "' --gltf --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const json summary = testing::load_json(dir_ / "out" / "summary.json");
  EXPECT_EQ(summary["status"], "diverged");
  const GlbFile f = read_glb(dir_ / "out" / kAnimationGlb);
  const json doc = doc_of(f);
  const json* w = sampler_for(doc, 0, "weights");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(accessor_floats(f, (*w)["input"]).size(), summary["frames"].get<size_t>());
  EXPECT_EQ(summary["frames"], 3);
}

TEST_F(ExportCli, ARigWithoutASkinExportsItsBonesBothWays) {
  const fs::path out = dir_ / "rig";
  const Outcome r = jawsim("run '" JAWSIM_SOURCE_ASSETS
                           "/scenes/jaw_open_close.json' --gltf "
                           "--no-render --duration 0.5 --out '" +
                           out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const GlbFile run_file = read_glb(out / kAnimationGlb);
  const json doc = doc_of(run_file);
  EXPECT_EQ(node_named(doc, "skin"), -1);
  EXPECT_NE(sampler_for(doc, node_named(doc, "mandible"), "rotation"), nullptr);
  const auto rotation = [](const GlbFile& f) {
    const json d = doc_of(f);
    return accessor_floats(f, (*sampler_for(d, node_named(d, "mandible"), "rotation"))["output"]);
  };
  fs::remove(out / kAnimationGlb);
  const Outcome e = jawsim("export '" + out.string() + "'");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  // The poses went through bodies.csv (%.17g): the same rotations to float precision.
  const std::vector<float> a = rotation(run_file), b = rotation(read_glb(out / kAnimationGlb));
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-6f) << i;
  const Outcome v = shell(validator_command(out / kAnimationGlb));
  EXPECT_EQ(v.exit_code, 0) << v.out;
}

// The food in animation.glb: the bundled carrot, one chewing cycle, swallowed whole at
// the end of its first breaking stroke (swallow_mass_kg just below its mass). The glb
// has a "food" mesh whose frames are the run's food_trace.csv to float precision, hidden
// (scale 0, STEP) from the swallow on; `jawsim export` of the folder gives the same; the
// Khronos validator finds no error and no warning in either.
TEST_F(ExportCli, TheFoodIsAnAnimatedMeshHiddenOnceSwallowed) {
  json j = testing::load_json(JAWSIM_SOURCE_ASSETS "/scenes/chew_carrot.json");
  const std::string meshes = JAWSIM_SOURCE_ASSETS "/meshes/";
  j["jaw"]["motion"]["chew"]["cycles"] = 1;
  j["duration_s"] = 1.0;
  j["fps"] = 30;
  j["food"]["swallow_mass_kg"] = 0.000394;  // the carrot is 0.396 g
  if (!fs::exists(meshes + "skull.obj")) GTEST_SKIP() << "assets/meshes not generated";
  const fs::path out = dir_ / "carrot";
  const Outcome r = jawsim("run '" + write_scene("carrot.json", j).string() +
                           "' --gltf --no-render --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const GlbFile glb = read_glb(out / kAnimationGlb);
  const json doc = doc_of(glb);
  const int food = node_named(doc, "food");
  ASSERT_GE(food, 0);
  // food_trace.csv, per frame time: the nodes' positions.
  std::map<double, std::vector<double>> trace;
  {
    std::ifstream in(out / kFoodTraceCsv);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line + "\n", kFoodTraceHeader);
    double t, x, y, z;
    int node;
    while (std::getline(in, line))
      if (std::sscanf(line.c_str(), "%lf,%d,%lf,%lf,%lf", &t, &node, &x, &y, &z) == 5)
        trace[t].insert(trace[t].end(), {x, y, z});
  }
  const std::vector<float> times =
      accessor_floats(glb, (*sampler_for(doc, food, "weights"))["input"]);
  const json* scale = sampler_for(doc, food, "scale");
  ASSERT_NE(scale, nullptr);
  EXPECT_EQ((*scale)["interpolation"], "STEP");
  const std::vector<float> s = accessor_floats(glb, (*scale)["output"]);
  ASSERT_EQ(s.size(), 3 * times.size());
  int shown = 0, hidden = 0;
  for (size_t k = 0; k < times.size(); ++k) {
    const auto row = std::find_if(trace.begin(), trace.end(), [&](const auto& e) {
      return std::abs(e.first - times[k]) < 1e-6;
    });
    const bool in_mouth = row != trace.end();
    EXPECT_EQ(s[3 * k], in_mouth ? 1.0f : 0.0f) << k;
    if (!in_mouth) {
      ++hidden;
      continue;
    }
    ++shown;
    const std::vector<float> x = skin_at(glb, food, static_cast<int>(k));
    ASSERT_EQ(x.size(), row->second.size());
    for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(x[i], row->second[i], 1e-6) << k << " " << i;
  }
  EXPECT_GT(shown, 10);
  EXPECT_GT(hidden, 3);  // swallowed before the end
  EXPECT_EQ(testing::load_json(out / "summary.json")["food"]["final_mass_kg"], 0.0);
  const Outcome v = shell(validator_command(out / kAnimationGlb));
  EXPECT_EQ(v.exit_code, 0) << v.out;
  EXPECT_NE(v.out.find(": 0 errors, 0 warnings"), std::string::npos) << v.out;
  // From the folder: the same food, frame by frame.
  fs::remove(out / kAnimationGlb);
  const Outcome e = jawsim("export '" + out.string() + "'");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const GlbFile again = read_glb(out / kAnimationGlb);
  const int food2 = node_named(doc_of(again), "food");
  ASSERT_GE(food2, 0);
  for (int k : {0, shown - 1, static_cast<int>(times.size()) - 1}) {
    const std::vector<float> a = skin_at(glb, food, k), b = skin_at(again, food2, k);
    ASSERT_EQ(a.size(), b.size());
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-6f) << k << " " << i;
  }
  EXPECT_EQ(accessor_floats(again, (*sampler_for(doc_of(again), food2, "scale"))["output"]), s);
  const Outcome v2 = shell(validator_command(out / kAnimationGlb));
  EXPECT_NE(v2.out.find(": 0 errors, 0 warnings"), std::string::npos) << v2.out;
}

TEST_F(ExportCli, OutputGltfMustBeABoolean) {
  json scene = testing::chain_scene();
  scene["output"]["gltf"] = 3;
  const fs::path p = write_scene("chain.json", scene);
  const Outcome r = jawsim("run '" + p.string() + "' --out '" + (dir_ / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("output.gltf"), std::string::npos) << r.err;
  EXPECT_EQ(lines(r.err), 1);
}

// --- viewer.html in headless Chromium ---------------------------------------------

/// A screenshot of the page opened at `hash` (e.g. "t=0.9") from the file system:
/// headless Chromium with SwiftShader's software WebGL, no network, no file-access flag.
render::Image screenshot(const fs::path& page, const std::string& hash, const fs::path& out) {
  const fs::path profile = out.parent_path() / ("chromium_profile_" + out.stem().string());
  const std::string cmd =
      "DBUS_SESSION_BUS_ADDRESS=disabled: chromium --headless --no-sandbox --use-angle=swiftshader "
      "--enable-unsafe-swiftshader --hide-scrollbars --no-first-run --disable-extensions "
      "--user-data-dir='" +
      profile.string() +
      "' --virtual-time-budget=3000 "
      "--window-size=640,560 --screenshot='" +
      out.string() + "' 'file://" + page.string() + "#" + hash + "'";
  const Outcome r = shell(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.out;
  return render::read_png(out);
}

/// Mean absolute difference of two pictures over a window given in fractions of the 3-D
/// view (the page's top 640 x 390 px), 0..255.
double mean_difference(const render::Image& a, const render::Image& b, double x0, double x1,
                       double y0, double y1) {
  const int W = 640, H = 390;
  double sum = 0.0;
  long n = 0;
  for (int y = int(y0 * H); y < int(y1 * H); ++y)
    for (int x = int(x0 * W); x < int(x1 * W); ++x, ++n)
      for (int c = 0; c < 3; ++c)
        sum += std::abs(int(a.pixel(x, y)[c]) - int(b.pixel(x, y)[c])) / 3.0;
  return sum / double(n);
}

/// Share of the 3-D view's pixels that differ from the page background (#1d2126).
double drawn_share(const render::Image& a) {
  long drawn = 0;
  for (int y = 0; y < 390; ++y)
    for (int x = 0; x < 640; ++x) {
      const std::uint8_t* p = a.pixel(x, y);
      drawn += std::abs(p[0] - 0x1d) + std::abs(p[1] - 0x21) + std::abs(p[2] - 0x26) > 24;
    }
  return double(drawn) / (640.0 * 390.0);
}

/// Share of a window's pixels (given as in mean_difference) whose RGB satisfies `is`.
template <class Pred>
double window_share(const render::Image& a, double x0, double x1, double y0, double y1, Pred is) {
  const int W = 640, H = 390;
  long hits = 0, n = 0;
  for (int y = int(y0 * H); y < int(y1 * H); ++y)
    for (int x = int(x0 * W); x < int(x1 * W); ++x, ++n) hits += is(a.pixel(x, y)) ? 1 : 0;
  return double(hits) / double(n);
}

/// Share of a window's pixels in the mouth cavity's dark red: red under 90 and over twice
/// the green and the blue (lit skin is pale, its red about 1.2 of its green; the
/// background, the bones and the teeth are grey).
double cavity_share(const render::Image& a, double x0, double x1, double y0, double y1) {
  return window_share(a, x0, x1, y0, y1, [](const std::uint8_t* p) {
    return p[0] < 90 && p[0] > 12 && p[0] > 2 * p[1] && p[0] > 2 * p[2];
  });
}

TEST_F(ExportCli, TheViewerShowsTheMouthOpenInChromium) {
  const fs::path page = eat_run() / kViewerHtml;
  const render::Image closed = screenshot(page, "t=0", dir_ / "closed.png");
  const render::Image open = screenshot(page, "t=0.9", dir_ / "open.png");
  ASSERT_EQ(closed.width, 640);
  ASSERT_EQ(open.height, 560);
  // Not blank: the head covers a good part of the view in both.
  EXPECT_GT(drawn_share(closed), 0.10);
  EXPECT_GT(drawn_share(open), 0.10);
  // Where the mouth is (lower middle of the head) the pictures differ; the forehead
  // (upper middle) does not move, so there they agree.
  const double mouth = mean_difference(closed, open, 0.42, 0.58, 0.60, 0.82);
  const double forehead = mean_difference(closed, open, 0.42, 0.58, 0.20, 0.35);
  EXPECT_GT(mouth, 30.0);
  EXPECT_LT(forehead, 3.0);
  // The skin toggle (from the hash): with the skin hidden the skull shows where the
  // forehead's skin was, so the forehead window changes; the head still fills the view.
  const render::Image bones = screenshot(page, "t=0.9&skin=0", dir_ / "bones.png");
  EXPECT_GT(drawn_share(bones), 0.10);
  EXPECT_GT(mean_difference(open, bones, 0.42, 0.58, 0.20, 0.35), 5.0);
  std::printf("drawn %.2f / %.2f, mean difference mouth %.1f, forehead %.2f\n", drawn_share(closed),
              drawn_share(open), mouth, forehead);
}

// eat.json on the closed coarse head (the skin's inside is behind the open mouth) over its
// first second, to the full 38 deg gape: through the open mouth the skin's inside shows as
// the dark red mouth cavity the offscreen renderer draws, not lit like its outside (as it
// was, pale, before the viewer drew it so); closed, none of it shows.
TEST_F(ExportCli, TheViewerDrawsTheHeadsInsideAsTheMouthCavity) {
  json j = eat_json_with_bundled_meshes();
  j["skin"]["face"]["mesh"] = kBundledMeshes + "head_coarse.glb";
  j["skin"]["face"]["eyes"] = kBundledMeshes + "eyes.obj";
  j["duration_s"] = 1.0;
  j["fps"] = 10;
  const fs::path out = dir_ / "head";
  const Outcome r = jawsim("run '" + write_scene("head.json", j).string() +
                           "' --no-render --gltf --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const render::Image closed = screenshot(out / kViewerHtml, "t=0", dir_ / "head_closed.png");
  const render::Image open = screenshot(out / kViewerHtml, "t=1", dir_ / "head_open.png");
  const double cavity_open = cavity_share(open, 0.42, 0.58, 0.60, 0.82);
  const double cavity_closed = cavity_share(closed, 0.42, 0.58, 0.60, 0.82);
  std::printf("mouth window in the cavity's dark red: open %.3f, closed %.3f\n", cavity_open,
              cavity_closed);
  EXPECT_GT(cavity_open, 0.05);
  EXPECT_LT(cavity_closed, 0.005);
}

/// Share of a window's pixels in the lips' pink: red above 100 and above 1.25 times the
/// green and 1.2 times the blue (lit skin's red is about 1.1 of its green and 1.15 of its
/// blue; the cavity is darker, bones and teeth grey).
double lip_share(const render::Image& a, double x0, double x1, double y0, double y1) {
  return window_share(a, x0, x1, y0, y1, [](const std::uint8_t* p) {
    return p[0] > 100 && p[0] > 1.25 * p[1] && p[0] > 1.2 * p[2];
  });
}

// The viewer colours the lips as the offscreen pictures do: the export writes the skin's
// lip field (_LIP_FIELD) and the page blends the lip colour in per fragment. The shared
// eat run (the coarse face) at t = 0: the mouth window (lower middle of the face) is
// measured 0.40 lip pink, the forehead none of it. Before, the page had no lip colour:
// 0 there.
TEST_F(ExportCli, TheViewerColoursTheLips) {
  const render::Image closed = screenshot(eat_run() / kViewerHtml, "t=0", dir_ / "lips.png");
  const double mouth = lip_share(closed, 0.44, 0.56, 0.58, 0.72);
  const double forehead = lip_share(closed, 0.42, 0.58, 0.15, 0.30);
  std::printf("lip pink: mouth window %.3f, forehead %.3f\n", mouth, forehead);
  EXPECT_GT(mouth, 0.10);
  EXPECT_LT(forehead, 0.001);
}

}  // namespace
}  // namespace jawsim
