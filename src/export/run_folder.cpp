#include "jawsim/export/run_folder.hpp"

#include "jawsim/base/errors.hpp"
#include "jawsim/export/export_recorder.hpp"
#include "jawsim/export/gltf_writer.hpp"
#include "jawsim/export/viewer_page.hpp"
#include "jawsim/face/lip_field.hpp"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

namespace jawsim {

namespace fs = std::filesystem;

namespace {

/// A text file of the run folder, line by line, with errors that name it and the line.
class LineFile {
 public:
  LineFile(const fs::path& path, const char* why_needed) : path_(path), in_(path) {
    if (!in_) {
      throw InputError(path.string(), "",
                       std::string("missing or unreadable (") + why_needed + ")");
    }
  }
  bool next(std::string& line) {
    if (!std::getline(in_, line)) return false;
    ++number_;
    return true;
  }
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(path_.string(), "line " + std::to_string(number_), problem);
  }
  void expect_header(const std::string& header) {
    std::string line;
    if (!next(line)) fail("empty file (expected the header '" + header + "')");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line != header) fail("header is '" + line + "', expected '" + header + "'");
  }
  /// Splits a CSV row into `n` fields.
  std::vector<std::string> fields(const std::string& line, size_t n) const {
    std::vector<std::string> out;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
    if (out.size() != n)
      fail(std::to_string(out.size()) + " fields, expected " + std::to_string(n));
    return out;
  }
  double number(const std::string& text) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v))
      fail("'" + text + "' is not a finite number");
    return v;
  }
  int integer(const std::string& text) const {
    const double v = number(text);
    if (v != std::floor(v) || v < 0 || v > 1e9) fail("'" + text + "' is not a node index");
    return static_cast<int>(v);
  }

 private:
  fs::path path_;
  std::ifstream in_;
  int number_ = 0;
};

/// Frames of trace.csv: times and positions (node order as written).
void read_trace(const fs::path& path, std::vector<double>& t_s, std::vector<Eigen::VectorXf>& x_W) {
  LineFile f(path, "the skin positions per frame: run with --trace or --gltf");
  f.expect_header("t,node,x,y,z");
  std::vector<float> frame;
  int expected_node = 0;
  int nodes = -1;
  auto close_frame = [&]() {
    if (nodes < 0) nodes = expected_node;
    if (expected_node != nodes)
      f.fail("frame at t = " + std::to_string(t_s.back()) + " has " +
             std::to_string(expected_node) + " nodes, the first frame " + std::to_string(nodes));
    x_W.push_back(Eigen::Map<const Eigen::VectorXf>(frame.data(), static_cast<long>(frame.size())));
    frame.clear();
    expected_node = 0;
  };
  for (std::string line; f.next(line);) {
    if (line.empty()) continue;
    const auto v = f.fields(line, 5);
    const double t = f.number(v[0]);
    const int node = f.integer(v[1]);
    if (node == 0 && expected_node > 0) close_frame();
    if (node == 0) t_s.push_back(t);
    if (t_s.empty() || node != expected_node)
      f.fail("node " + std::to_string(node) + ", expected " + std::to_string(expected_node));
    if (t != t_s.back()) f.fail("time changes inside a frame");
    for (int c = 0; c < 3; ++c) frame.push_back(static_cast<float>(f.number(v[2 + c])));
    ++expected_node;
  }
  if (expected_node > 0) close_frame();
  if (t_s.empty()) f.fail("no frame");
}

/// `o NAME` objects of an OBJ with `v x y z` and `f a b c` (1-based, triangles).
struct ObjObject {
  std::string name;
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> f;
};

std::vector<ObjObject> read_obj(const fs::path& path, const char* why_needed) {
  LineFile f(path, why_needed);
  std::vector<ObjObject> out;
  int base = 0, total = 0;
  for (std::string line; f.next(line);) {
    std::istringstream ss(line);
    std::string tag;
    if (!(ss >> tag) || tag[0] == '#') continue;
    if (tag == "o") {
      if (!out.empty()) base = total;
      out.push_back({});
      ss >> out.back().name;
      continue;
    }
    if (out.empty()) out.push_back({});
    ObjObject& o = out.back();
    if (tag == "v") {
      std::string a, b, c;
      if (!(ss >> a >> b >> c)) f.fail("a 'v' line needs three numbers");
      o.v.emplace_back(f.number(a), f.number(b), f.number(c));
      ++total;
    } else if (tag == "f") {
      std::array<int, 3> t{};
      std::string extra;
      for (int& i : t) {
        std::string s;
        if (!(ss >> s)) f.fail("an 'f' line needs three vertices (triangles only)");
        i = static_cast<int>(f.number(s.substr(0, s.find('/')))) - 1 - base;
        if (i < 0 || i >= static_cast<int>(o.v.size()))
          f.fail("face vertex '" + s + "' out of range");
      }
      if (ss >> extra) f.fail("an 'f' line with more than three vertices (triangles only)");
      o.f.push_back(t);
    }
  }
  return out;
}

/// The food of a run folder: food.obj's surface and food_trace.csv's nodes per frame
/// (times among the frames', t_s; a frame without rows: swallowed, hidden).
DeformingMesh read_food(const fs::path& dir, const std::vector<double>& t_s) {
  const std::vector<ObjObject> obj =
      read_obj(dir / kFoodObj, "the food's surface, written by jawsim run");
  if (obj.size() != 1 || obj[0].v.empty() || obj[0].f.empty())
    throw InputError((dir / kFoodObj).string(), "",
                     "expected one object 'food' with vertices and faces");
  const size_t n = obj[0].v.size();
  LineFile f(dir / kFoodTraceCsv, "the food's nodes per frame, written by jawsim run");
  std::string header = kFoodTraceHeader;
  header.pop_back();
  f.expect_header(header);
  std::vector<std::vector<Vec3>> x(t_s.size());
  size_t k = 0;  // the frame of the rows being read
  for (std::string line; f.next(line);) {
    if (line.empty()) continue;
    const auto v = f.fields(line, 5);
    const double t = f.number(v[0]);
    while (k < t_s.size() && static_cast<float>(t_s[k]) < static_cast<float>(t)) ++k;
    if (k == t_s.size() || static_cast<float>(t_s[k]) != static_cast<float>(t))
      f.fail("time " + v[0] + " is not a frame time of bodies.csv (or goes back)");
    const int node = f.integer(v[1]);
    if (node != static_cast<int>(x[k].size()) || x[k].size() >= n)
      f.fail("node " + std::to_string(node) + ", expected " + std::to_string(x[k].size()) +
             " (food.obj has " + std::to_string(n) + ")");
    x[k].emplace_back(f.number(v[2]), f.number(v[3]), f.number(v[4]));
  }
  for (size_t j = 0; j < x.size(); ++j)
    if (!x[j].empty() && x[j].size() != n)
      f.fail("the frame at t = " + std::to_string(t_s[j]) + " has " + std::to_string(x[j].size()) +
             " nodes, food.obj " + std::to_string(n));
  return food_mesh(obj[0].v, obj[0].f, x);
}

void read_bodies_csv(const fs::path& path, std::vector<double>& t_s, std::vector<Iso3>& X_WS,
                     std::vector<Iso3>& X_WM) {
  LineFile f(path, "the skull's and mandible's poses per frame, written by jawsim run");
  std::string header = kBodiesCsvHeader;
  header.pop_back();
  f.expect_header(header);
  for (std::string line; f.next(line);) {
    if (line.empty()) continue;
    const auto v = f.fields(line, 9);
    double n[7];
    for (int i = 0; i < 7; ++i) n[i] = f.number(v[2 + i]);
    Eigen::Quaterniond q(n[3], n[4], n[5], n[6]);
    if (std::abs(q.norm() - 1.0) > 1e-6) f.fail("rotation quaternion is not of unit length");
    Iso3 X = Iso3::Identity();
    X.linear() = q.normalized().toRotationMatrix();
    X.translation() = Vec3(n[0], n[1], n[2]);
    const double t = f.number(v[0]);
    if (v[1] == "skull") {
      t_s.push_back(t);
      X_WS.push_back(X);
    } else if (v[1] == "mandible") {
      if (X_WM.size() + 1 != X_WS.size() || t != t_s.back())
        f.fail("mandible row without its skull row");
      X_WM.push_back(X);
    } else {
      f.fail("unknown body '" + v[1] + "' (expected skull or mandible)");
    }
  }
  if (X_WM.size() != X_WS.size()) f.fail("the last frame has no mandible row");
}

std::vector<JawCurvePoint> read_jaw_csv(const fs::path& path) {
  LineFile f(path, "the jaw's opening curve");
  f.expect_header("t,rot_x_rad,rot_y_rad,rot_z_rad,trans_x_m,trans_y_m,trans_z_m,teeth_gap_m");
  std::vector<JawCurvePoint> out;
  for (std::string line; f.next(line);) {
    if (line.empty()) continue;
    const auto v = f.fields(line, 8);
    out.push_back({f.number(v[0]), f.number(v[1])});
  }
  return out;
}

std::string folder_title(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  if (in) {
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_object() && j.contains("name") && j["name"].is_string()) return j["name"];
    if (j.is_object() && j.contains("scene") && j["scene"].is_string()) return j["scene"];
  }
  return dir.filename().string();
}

/// Writes bytes to a temporary name beside `path`, then renames it into place.
void replace_file(const fs::path& path, const void* data, size_t size) {
  const fs::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      throw std::runtime_error("cannot write '" + tmp.string() + "': " + std::strerror(errno));
    }
  }
  fs::rename(tmp, path);
}

}  // namespace

ExportScene read_run_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir.string(), "", "not a folder (expected the output folder of a jawsim run)");
  ExportScene s;
  s.title = folder_title(dir);
  const bool face = fs::exists(dir / "skin_initial.obj", ec);
  // A jaw scene's run writes jaw.csv, bodies.csv and bodies.obj: any of them marks one.
  const bool jaw = fs::exists(dir / "jaw.csv", ec) || fs::exists(dir / kBodiesCsv, ec) ||
                   fs::exists(dir / kBodiesObj, ec);
  const bool trace = fs::exists(dir / "trace.csv", ec);
  if (face || trace || !jaw) {  // a skin, or nothing else to export: trace.csv is needed
    DeformingMesh skin;
    skin.name = "skin";
    read_trace(dir / "trace.csv", s.t_s, skin.x_W);
    if (face) {
      const std::vector<ObjObject> obj = read_obj(dir / "skin_initial.obj", "the skin's faces");
      if (obj.size() != 1 || static_cast<long>(obj[0].v.size() * 3) != skin.x_W[0].size())
        throw InputError((dir / "skin_initial.obj").string(), "",
                         std::to_string(obj.empty() ? 0 : obj[0].v.size()) +
                             " vertices, but trace.csv has " +
                             std::to_string(skin.x_W[0].size() / 3) + " nodes per frame");
      skin.triangles = obj[0].f;
      Eigen::VectorXd rest(3 * static_cast<Eigen::Index>(obj[0].v.size()));
      for (size_t i = 0; i < obj[0].v.size(); ++i) rest.segment<3>(3 * i) = obj[0].v[i];
      skin.lip_field = lip_field_if_any(rest, skin.triangles);
    }
    s.deforming.push_back(std::move(skin));
  }
  if (jaw) {
    s.jaw = read_jaw_csv(dir / "jaw.csv");
    std::vector<double> t_s;
    std::vector<Iso3> X_WS, X_WM;
    read_bodies_csv(dir / kBodiesCsv, t_s, X_WS, X_WM);
    const std::vector<ObjObject> obj =
        read_obj(dir / kBodiesObj, "the rig's meshes, written by jawsim run");
    if (s.t_s.empty()) s.t_s = t_s;
    if (t_s.size() < s.t_s.size())
      throw InputError(
          (dir / kBodiesCsv).string(), "",
          std::to_string(t_s.size()) + " frames, trace.csv has " + std::to_string(s.t_s.size()));
    for (const ObjObject& o : obj) {
      RigidPart p = is_eye_part(o.name) ? eye_part(o.name, {}, {}) : RigidPart{};
      p.name = o.name;
      if (!is_eye_part(o.name)) {
        p.group =
            o.name.find("teeth") != std::string::npos ? ExportGroup::kTeeth : ExportGroup::kBones;
        if (p.group == ExportGroup::kTeeth) p.rgba = {0.97f, 0.96f, 0.90f, 1.0f};
      }
      p.p_B = o.v;
      p.triangles = o.f;
      const std::vector<Iso3>& X = rig_part_body(o.name) == BodyId::kMandible ? X_WM : X_WS;
      p.X_WB.assign(X.begin(), X.begin() + static_cast<long>(s.t_s.size()));
      s.rigid.push_back(std::move(p));
    }
    if (s.jaw.size() > s.t_s.size()) s.jaw.resize(s.t_s.size());
    if (fs::exists(dir / kFoodObj, ec)) s.deforming.push_back(read_food(dir, s.t_s));
  }
  try {
    check_export_scene(s);
  } catch (const std::invalid_argument& e) {
    throw InputError(dir.string(), "", e.what());
  }
  return s;
}

size_t write_animation_files(const ExportScene& scene, const fs::path& dir) {
  const std::vector<std::uint8_t> glb = write_glb(scene);
  const std::string html = viewer_html(scene, glb, viewer_asset_dir());
  replace_file(dir / kAnimationGlb, glb.data(), glb.size());
  replace_file(dir / kViewerHtml, html.data(), html.size());
  return glb.size();
}

size_t export_run_folder(const fs::path& dir) {
  return write_animation_files(read_run_folder(dir), dir);
}

}  // namespace jawsim
