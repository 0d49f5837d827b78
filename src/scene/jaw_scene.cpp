// The scene's "jaw" object. Every key is optional and has the default shown:
//
// "jaw": {
//   "meshes": {"skull": P, "mandible": P, "upper_teeth": P, "lower_teeth": P},
//             // paths relative to the scene file's folder; absent: the bundled
//             // asset_dir()/meshes/<key>.obj
//   "mass_kg": 0.2,
//   "incisal_point_m": [x, y, z],   // default: the most anterior lower-teeth vertex
//   "joint": {"origin_m": [0, 0, 0],
//             "opening_deg": [-2, 40], "lateral_deg": [-5, 5], "roll_deg": [0, 0],
//             "lateral_mm": [-2, 2], "vertical_mm": [-9, 1], "protrusion_mm": [0, 10],
//             "stop_erp": 0.8, "stop_cfm": 0},      // [lower, upper]: equal = locked,
//                                                    // lower > upper = free (Bullet)
//   "servo": {"max_torque_Nm": 3, "max_force_N": 50, "rotation_speed_deg_s": 343.8,
//             "translation_speed_mm_s": 150, "erp": 0.9},
//   "motion": {"keyframes": [{"t_s": 0, "opening_deg": 0, "lateral_deg": 0,
//                             "protrusion_mm": 0, "lateral_mm": 0, "vertical_mm": 0}, ...]
//              | "open_close": {"start_s": 0.2, "open_s": 0.6, "hold_s": 0.6,
//                               "close_s": 0.6, "rest_s": 0.3, "repeat": 1,
//                               "gape_deg": G | "gape_mm": G, "closed_deg": 0}
//              | "chew": {"cycles": 4, "frequency_hz": 1.57, "start_s": 0.2,
//                         "gape_mm": 18 | "gape_deg": G, "lateral_mm": 5.5,
//                         "side": "left", "bennett_mm": 1, "open_fraction": 0.35,
//                         "contact_fraction": 0.15, "contact_lateral_fraction": 0.3,
//                         "closed_deg": -1, "start_phase": 0},
//              "condylar_guidance": {"enabled": true, "hinge_deg": 12,
//                                    "glide_mm_per_deg": 0.4, "incline_deg": 40,
//                                    "blend_deg": 2}},
//   "bullet": {"dt_s": 0.001, "solver_iterations": 50, "solver_residual": 0, "margin_m": 0.0003,
//              "friction": 0.1}
// }
// Gapes in mm are the displacement of the incisal point (with guidance); a chew's
// lateral_mm is the lateral shift of the incisal point, bennett_mm of it by the
// condyles' shift and the rest by a rotation about the skull's vertical axis through
// the joint, measured with the teeth together. Validation messages name the scene
// file, the key path and the problem; a motion the servos cannot follow (approach
// speed below 1.2 x the motion's peak rate) is refused, naming the axis.

#include "jaw_scene.hpp"

#include "jawsim/base/install_paths.hpp"
#include "jawsim/rig/mass_properties.hpp"
#include "jawsim/scene/scene.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace jawsim {

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMm = 1e-3;
/// A servo's approach speed must exceed the motion's peak rate by this factor.
constexpr double kServoSpeedMargin = 1.2;

std::string str(double x) {
  std::ostringstream os;
  os.precision(6);
  os << x;
  return os.str();
}

// --- meshes ---------------------------------------------------------------

std::filesystem::path resolve_mesh(const JsonReader& meshes, const char* key,
                                   const std::filesystem::path& scene_dir) {
  if (auto p = meshes.find(key)) {
    const std::filesystem::path given = p->as_string();
    if (given.empty()) p->fail("expected a mesh file path, got an empty string");
    return given.is_absolute() ? given : scene_dir / given;
  }
  return asset_dir() / "meshes" / (std::string(key) + ".obj");
}

// The thinnest extent of a point set: the square root of its covariance's smallest
// eigenvalue (0 for points in one plane).
double thinnest_extent(const std::vector<Vec3>& points) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& v : points) mean += v;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& v : points) cov += (v - mean) * (v - mean).transpose();
  cov /= static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(0.0, es.eigenvalues()(0)));
}

// A tooth collides as its convex hull: it needs vertices spanning a volume.
void check_teeth_have_volume(const std::vector<TriangleMesh>& teeth,
                             const std::filesystem::path& file, const std::string& scene_file,
                             const std::string& key_path) {
  for (const TriangleMesh& t : teeth) {
    if (t.vertices.size() < 4 || thinnest_extent(t.vertices) < 1e-6) {
      throw InputError(scene_file, key_path,
                       "object '" + t.name + "' of mesh file '" + file.string() +
                           "' is flat: a tooth needs a convex hull with volume");
    }
  }
}

// The meshes that give the mandible its mass must be closed: every edge shared by
// exactly two triangles, or their volume integrals mean nothing.
void check_closed(const std::vector<TriangleMesh>& objects, const std::filesystem::path& file,
                  const std::string& scene_file, const std::string& key_path) {
  for (const TriangleMesh& m : objects) {
    std::vector<std::pair<int, int>> edges;
    edges.reserve(3 * m.triangles.size());
    for (const auto& t : m.triangles) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        edges.emplace_back(std::min(a, b), std::max(a, b));
      }
    }
    std::sort(edges.begin(), edges.end());
    for (std::size_t i = 0; i < edges.size();) {
      std::size_t j = i;
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      if (j - i != 2) {
        throw InputError(scene_file, key_path,
                         "object '" + m.name + "' of mesh file '" + file.string() +
                             "' is not closed (an edge is shared by " + std::to_string(j - i) +
                             " triangles, not 2): its volume and inertia are undefined");
      }
      i = j;
    }
  }
}

std::shared_ptr<const JawGeometry> read_meshes(const JsonReader& jaw,
                                               const std::filesystem::path& scene_dir) {
  const nlohmann::json empty = nlohmann::json::object();
  const std::optional<JsonReader> given = jaw.find("meshes");
  const JsonReader meshes =
      given ? *given : JsonReader(empty, jaw.child_path("meshes"), jaw.file());
  meshes.expect_object({"skull", "mandible", "upper_teeth", "lower_teeth"});
  auto geometry = std::make_shared<JawGeometry>();
  struct Slot {
    const char* key;
    std::vector<TriangleMesh>* objects;
    std::string* file;
  };
  const Slot slots[] = {{"skull", &geometry->skull, &geometry->skull_file},
                        {"mandible", &geometry->mandible, &geometry->mandible_file},
                        {"upper_teeth", &geometry->upper_teeth, &geometry->upper_teeth_file},
                        {"lower_teeth", &geometry->lower_teeth, &geometry->lower_teeth_file}};
  for (const Slot& slot : slots) {
    const std::filesystem::path file = resolve_mesh(meshes, slot.key, scene_dir);
    const std::string key_path = meshes.child_path(slot.key);
    *slot.objects = load_mesh_objects(file, jaw.file(), key_path);
    *slot.file = file.string();
    if (slot.objects == &geometry->upper_teeth || slot.objects == &geometry->lower_teeth) {
      check_teeth_have_volume(*slot.objects, file, jaw.file(), key_path);
    }
    if (slot.objects == &geometry->mandible || slot.objects == &geometry->lower_teeth) {
      check_closed(*slot.objects, file, jaw.file(), key_path);
    }
  }
  return geometry;
}

// --- joint ----------------------------------------------------------------

// [lower, upper], or "free" for an unlimited axis. Bullet reads lower > upper as free;
// written as numbers that is far more often a slip than intent, so it is refused.
AxisLimit read_limit(const JsonReader& r, int axis) {
  if (r.json().is_string()) {
    if (r.as_string() != "free") r.fail("expected [lower, upper] or \"free\"");
    return AxisLimit{1.0, -1.0};  // lower > upper: Bullet's free axis
  }
  if (!r.json().is_array() || r.json().size() != 2)
    r.fail("expected [lower, upper] (2 numbers) or \"free\"");
  const double unit = jaw_axis_unit_to_si(axis);
  AxisLimit l{r.element(0).as_number() * unit, r.element(1).as_number() * unit};
  if (l.lower > l.upper) {
    r.fail("lower " + str(l.lower / unit) + " is above upper " + str(l.upper / unit) +
           " (write \"free\" for an unlimited axis)");
  }
  const double bound = axis == kLateralRotation ? 90.0 : 180.0;
  if (is_rotation_axis(axis) &&
      (std::abs(l.lower) >= bound * kDeg || std::abs(l.upper) >= bound * kDeg)) {
    r.fail(std::string(axis == kLateralRotation ? "the middle Euler axis must stay inside"
                                                : "must lie inside") +
           " (-" + str(bound) + ", " + str(bound) + ") deg, got [" + str(l.lower / kDeg) + ", " +
           str(l.upper / kDeg) + "]");
  }
  return l;
}

JawJointSpec read_joint(const JsonReader& r) {
  r.expect_object({"origin_m", "opening_deg", "lateral_deg", "roll_deg", "lateral_mm",
                   "vertical_mm", "protrusion_mm", "stop_erp", "stop_cfm"});
  JawJointSpec j;
  j.origin_S = r.vec3("origin_m", j.origin_S);
  for (int a = 0; a < kJawAxisCount; ++a) {
    if (auto l = r.find(jaw_axis_key(a))) j.limits[a] = read_limit(*l, a);
  }
  j.stop_erp = r.number("stop_erp", j.stop_erp, Range::kPositive);
  if (j.stop_erp > 1.0) r.at("stop_erp").fail("must be in (0, 1], got " + str(j.stop_erp));
  j.stop_cfm = r.number("stop_cfm", j.stop_cfm, Range::kNonNegative);
  return j;
}

JawServoSpec read_servo(const JsonReader& r) {
  r.expect_object(
      {"max_torque_Nm", "max_force_N", "rotation_speed_deg_s", "translation_speed_mm_s", "erp"});
  JawServoSpec s;
  s.max_torque_Nm = r.number("max_torque_Nm", s.max_torque_Nm, Range::kPositive);
  s.max_force_N = r.number("max_force_N", s.max_force_N, Range::kPositive);
  s.rotation_speed_rad_s =
      r.number("rotation_speed_deg_s", s.rotation_speed_rad_s / kDeg, Range::kPositive) * kDeg;
  s.translation_speed_m_s =
      r.number("translation_speed_mm_s", s.translation_speed_m_s / kMm, Range::kPositive) * kMm;
  s.erp = r.number("erp", s.erp, Range::kPositive);
  if (s.erp > 1.0) r.at("erp").fail("must be in (0, 1], got " + str(s.erp));
  return s;
}

JawBulletSpec read_bullet(const JsonReader& r) {
  r.expect_object({"dt_s", "solver_iterations", "solver_residual", "margin_m", "friction"});
  JawBulletSpec b;
  b.dt_s = r.number("dt_s", b.dt_s, Range::kPositive);
  if (b.dt_s > 0.01) r.at("dt_s").fail("must be at most 0.01 s, got " + str(b.dt_s));
  b.solver_iterations = r.integer("solver_iterations", b.solver_iterations, 1, 10000);
  b.solver_residual = r.number("solver_residual", b.solver_residual, Range::kNonNegative);
  b.margin_m = r.number("margin_m", b.margin_m, Range::kPositive);
  if (b.margin_m > 0.002) r.at("margin_m").fail("must be at most 0.002 m, got " + str(b.margin_m));
  b.friction = r.number("friction", b.friction, Range::kNonNegative);
  return b;
}

// --- motion ---------------------------------------------------------------

// Fails unless value lies in the open interval (0, 1).
double fraction(const JsonReader& r, const char* key, double fallback) {
  const double f = r.number(key, fallback, Range::kPositive);
  if (f >= 1.0) r.at(key).fail("must be in (0, 1), got " + str(f));
  return f;
}

std::vector<JawKeyframe> read_keyframes(const JsonReader& r) {
  const std::size_t count = r.expect_array();
  if (count == 0) r.fail("give at least one keyframe");
  std::vector<JawKeyframe> keys(count);
  for (std::size_t i = 0; i < count; ++i) {
    const JsonReader e = r.element(i);
    e.expect_object(
        {"t_s", "opening_deg", "lateral_deg", "protrusion_mm", "lateral_mm", "vertical_mm"});
    keys[i].t_s = e.at("t_s").as_number(Range::kNonNegative);
    if (i > 0 && keys[i].t_s <= keys[i - 1].t_s) {
      e.at("t_s").fail("must be later than the previous keyframe's (" + str(keys[i - 1].t_s) +
                       " s), got " + str(keys[i].t_s));
    }
    for (int a : {kOpening, kLateralRotation, kProtrusion, kLateralShift, kVertical}) {
      keys[i].q.set(a, e.number(jaw_axis_key(a), 0.0) * jaw_axis_unit_to_si(a));
    }
  }
  return keys;
}

CondylarGuidance read_guidance(const JsonReader& r) {
  r.expect_object({"enabled", "hinge_deg", "glide_mm_per_deg", "incline_deg", "blend_deg"});
  CondylarGuidance g;
  g.enabled = r.boolean("enabled", true);
  // 12 deg: about 20 mm at incisors 92 mm from the hinge, the end of the hinge phase.
  g.hinge_rad = r.number("hinge_deg", 12.0, Range::kNonNegative) * kDeg;
  // 0.4 mm/deg: about 11 mm of condylar travel at 40 deg (12-20 mm observed).
  g.glide_m_per_rad = r.number("glide_mm_per_deg", 0.4, Range::kNonNegative) * kMm / kDeg;
  g.incline_rad = r.number("incline_deg", 40.0) * kDeg;
  if (std::abs(g.incline_rad) >= 80.0 * kDeg) {
    r.at("incline_deg").fail("must lie inside (-80, 80) deg, got " + str(g.incline_rad / kDeg));
  }
  g.blend_rad = r.number("blend_deg", 2.0, Range::kNonNegative) * kDeg;
  return g;
}

// The opening of a gape given as gape_deg or gape_mm (exactly one when required).
double read_gape(const JsonReader& r, const JawRigSpec& spec, bool required, double default_mm) {
  const bool deg = r.has("gape_deg"), mm = r.has("gape_mm");
  if (deg && mm) r.fail("give one of 'gape_deg' or 'gape_mm', not both");
  if (!deg && !mm && required) r.fail("give one of 'gape_deg' or 'gape_mm'");
  if (deg) return r.at("gape_deg").as_number(Range::kPositive) * kDeg;
  const double gape_m = (mm ? r.at("gape_mm").as_number(Range::kPositive) : default_mm) * kMm;
  const double upper =
      spec.joint.limits[kOpening].limited() ? spec.joint.limits[kOpening].upper : 80.0 * kDeg;
  const double opening = opening_for_incisal_gape(gape_m, spec.joint, spec.motion.guidance,
                                                  spec.incisal_point_M, upper);
  if (std::isnan(opening)) {
    const std::string what = "a gape of " + str(gape_m / kMm) +
                             " mm at the incisors needs more than the opening limit of " +
                             str(upper / kDeg) + " deg";
    if (mm) r.at("gape_mm").fail(what);
    r.fail(what);
  }
  return opening;
}

OpenCloseSpec read_open_close(const JsonReader& r, const JawRigSpec& spec) {
  r.expect_object({"start_s", "open_s", "hold_s", "close_s", "rest_s", "repeat", "gape_deg",
                   "gape_mm", "closed_deg"});
  OpenCloseSpec s;
  s.start_s = r.number("start_s", s.start_s, Range::kNonNegative);
  s.open_s = r.number("open_s", s.open_s, Range::kPositive);
  s.hold_s = r.number("hold_s", s.hold_s, Range::kNonNegative);
  s.close_s = r.number("close_s", s.close_s, Range::kPositive);
  s.rest_s = r.number("rest_s", s.rest_s, Range::kNonNegative);
  s.repeat = r.integer("repeat", s.repeat, 1, 100000);
  s.gape_rad = read_gape(r, spec, true, 0.0);
  s.closed_rad = r.number("closed_deg", 0.0) * kDeg;
  return s;
}

ChewSpec read_chew(const JsonReader& r, const JawRigSpec& spec) {
  r.expect_object({"cycles", "frequency_hz", "start_s", "gape_mm", "gape_deg", "lateral_mm", "side",
                   "bennett_mm", "open_fraction", "contact_fraction", "contact_lateral_fraction",
                   "closed_deg", "start_phase"});
  ChewSpec s;
  s.cycles = r.integer("cycles", s.cycles, 1, 1000000);
  s.frequency_hz = r.number("frequency_hz", s.frequency_hz, Range::kPositive);
  s.start_s = r.number("start_s", s.start_s, Range::kNonNegative);
  s.gape_rad = read_gape(r, spec, false, 18.0);  // Hannam 2008: 15-20 mm
  s.open_fraction = fraction(r, "open_fraction", s.open_fraction);
  s.contact_fraction = fraction(r, "contact_fraction", s.contact_fraction);
  if (s.open_fraction + s.contact_fraction >= 1.0) {
    r.at("contact_fraction")
        .fail("open_fraction + contact_fraction must be < 1 (leaving time to close), got " +
              str(s.open_fraction + s.contact_fraction));
  }
  s.contact_fraction_of_lateral =
      r.number("contact_lateral_fraction", s.contact_fraction_of_lateral, Range::kNonNegative);
  if (s.contact_fraction_of_lateral > 1.0) {
    r.at("contact_lateral_fraction")
        .fail("must be in [0, 1], got " + str(s.contact_fraction_of_lateral));
  }
  s.closed_rad = r.number("closed_deg", -1.0) * kDeg;
  s.start_phase = r.number("start_phase", 0.0, Range::kNonNegative);
  if (!(s.start_phase < 1.0))
    r.at("start_phase").fail("must be in [0, 1), got " + str(s.start_phase));
  double side = 1.0;  // the subject's left is +X
  if (auto sr = r.find("side"))
    side = sr->as_choice<double>("side", {{"left", 1.0}, {"right", -1.0}});
  const double lateral_m = r.number("lateral_mm", 5.5, Range::kNonNegative) * kMm;  // Hannam
  const double bennett_m = r.number("bennett_mm", 1.0, Range::kNonNegative) * kMm;
  if (bennett_m > lateral_m) {
    r.at("bennett_mm")
        .fail("must not exceed lateral_mm (" + str(lateral_m / kMm) + " mm), got " +
              str(bennett_m / kMm));
  }
  // In occlusion (opening 0) the incisal point's lateral shift is z_i sin(rot_y) +
  // trans_x, z_i its distance ahead of the joint (the lateral rotation is about the
  // skull's vertical axis; lateral_mm is the shift with the teeth together).
  const double z_i = spec.incisal_point_M.z() - spec.joint.origin_S.z();
  const double sine = (lateral_m - bennett_m) / z_i;
  if (!(z_i > 0.0) || std::abs(sine) >= 1.0) {
    r.at("lateral_mm")
        .fail("cannot be reached by a lateral rotation: the incisal point is " + str(z_i / kMm) +
              " mm ahead of the joint");
  }
  s.lateral_rad = side * std::asin(sine);
  s.bennett_m = side * bennett_m;
  return s;
}

JawMotionSpec read_motion(const JsonReader& r, JawRigSpec& spec) {
  r.expect_object({"keyframes", "open_close", "chew", "condylar_guidance"});
  JawMotionSpec& m = spec.motion;
  if (auto g = r.find("condylar_guidance")) m.guidance = read_guidance(*g);
  const int given =
      (r.has("keyframes") ? 1 : 0) + (r.has("open_close") ? 1 : 0) + (r.has("chew") ? 1 : 0);
  if (given > 1) r.fail("give at most one of 'keyframes', 'open_close' or 'chew'");
  if (auto k = r.find("keyframes")) {
    m.kind = JawMotionSpec::Kind::kKeyframes;
    m.keyframes = read_keyframes(*k);
  } else if (auto o = r.find("open_close")) {
    m.kind = JawMotionSpec::Kind::kOpenClose;
    m.open_close = read_open_close(*o, spec);
  } else if (auto c = r.find("chew")) {
    m.kind = JawMotionSpec::Kind::kChew;
    m.chew = read_chew(*c, spec);
  }
  return m;
}

// Servos in Bullet's servo mode move at most at their approach speed: refuse a
// motion they cannot follow, naming the axis.
void check_servo_speeds(const JsonReader& jaw, const JawRigSpec& spec) {
  const JawTrajectory trajectory(spec.motion);
  for (int a = 0; a < kJawAxisCount; ++a) {
    if (spec.joint.limits[a].locked()) continue;
    const bool rot = is_rotation_axis(a);
    const double speed = rot ? spec.servo.rotation_speed_rad_s : spec.servo.translation_speed_m_s;
    const double peak = trajectory.peak_rate(a);
    if (speed >= kServoSpeedMargin * peak) continue;
    const double unit = jaw_axis_unit_to_si(a);
    const std::string u = rot ? " deg/s" : " mm/s";
    const char* key = rot ? "rotation_speed_deg_s" : "translation_speed_mm_s";
    const std::string problem = str(speed / unit) + u + " cannot track the motion's peak " +
                                jaw_axis_key(a) + " rate of " + str(peak / unit) + u +
                                " (needs at least " + str(kServoSpeedMargin) + " times it)";
    throw InputError(jaw.file(), jaw.child_path("servo") + "." + key, problem);
  }
}

// A motion that asks for more than a limit allows is not refused: the joint's stop
// holds the jaw at the limit (Bullet clamps it, and so does the render's target pose).
// The user is told, per axis, how far the motion goes and where the joint stops it.
void warn_motion_beyond_limits(const JsonReader& jaw, const JawRigSpec& spec,
                               std::vector<std::string>& warnings) {
  if (!jaw.has("motion")) return;
  const JawTrajectory trajectory(spec.motion);
  const double end = trajectory.end_s();
  const int samples = 1 + static_cast<int>(std::ceil(end / 1e-3));  // every 1 ms
  for (int a = 0; a < kJawAxisCount; ++a) {
    const AxisLimit& lim = spec.joint.limits[a];
    if (lim.free()) continue;
    double lo = 0.0, hi = 0.0;
    for (int k = 0; k <= samples; ++k) {
      const double q = trajectory.target(end * k / samples).get(a);
      lo = k == 0 ? q : std::min(lo, q);
      hi = k == 0 ? q : std::max(hi, q);
    }
    const double unit = jaw_axis_unit_to_si(a);
    const double tol = 1e-9 * unit;
    if (lo >= lim.lower - tol && hi <= lim.upper + tol) continue;
    const bool above = hi > lim.upper + tol;
    const double reach = above ? hi : lo, stop = above ? lim.upper : lim.lower;
    const std::string key = jaw_axis_key(a);
    const std::string u = key.substr(key.rfind('_') + 1);
    warnings.push_back(jaw.file() + ": " + jaw.child_path("motion") + ": " +
                       key.substr(0, key.rfind('_')) + " reaches " + str(reach / unit) + " " + u +
                       ", beyond jaw.joint." + key + " [" + str(lim.lower / unit) + ", " +
                       str(lim.upper / unit) + "]: the joint stops it at " + str(stop / unit) +
                       " " + u);
  }
}

Vec3 most_anterior_vertex(const std::vector<TriangleMesh>& teeth) {
  Vec3 best(0.0, 0.0, -std::numeric_limits<double>::infinity());
  for (const TriangleMesh& t : teeth) {
    for (const Vec3& v : t.vertices) {
      if (v.z() > best.z()) best = v;
    }
  }
  return best;
}

}  // namespace

JawRigSpec read_jaw(const JsonReader& r, const std::filesystem::path& scene_dir,
                    const Vec3& gravity_W, std::vector<std::string>& warnings) {
  r.expect_object({"meshes", "mass_kg", "incisal_point_m", "joint", "servo", "motion", "bullet"});
  JawRigSpec spec;
  spec.gravity_W = gravity_W;
  spec.mass_kg = r.number("mass_kg", spec.mass_kg, Range::kPositive);
  if (auto j = r.find("joint")) spec.joint = read_joint(*j);
  if (auto s = r.find("servo")) spec.servo = read_servo(*s);
  if (auto b = r.find("bullet")) spec.bullet = read_bullet(*b);
  spec.geometry = read_meshes(r, scene_dir);
  std::vector<const TriangleMesh*> solids;
  for (const auto& m : spec.geometry->mandible) solids.push_back(&m);
  for (const auto& m : spec.geometry->lower_teeth) solids.push_back(&m);
  if (!(solid_mass_properties(solids, spec.mass_kg).volume_m3 > 0.0)) {
    throw InputError(r.file(), r.child_path("meshes") + ".mandible",
                     "the mandible and lower teeth meshes enclose no volume");
  }
  spec.incisal_point_M =
      r.vec3("incisal_point_m", most_anterior_vertex(spec.geometry->lower_teeth));
  if (auto m = r.find("motion")) read_motion(*m, spec);
  check_servo_speeds(r, spec);
  warn_motion_beyond_limits(r, spec, warnings);
  return spec;
}

}  // namespace jawsim
