// The open mouth (issue 5): with the jaw at full gape the skin must cover the bones and
// teeth; they may show only through the mouth opening. Checked on the real eat.json
// motion (jaw rig, condylar glide, default face) against the meshes the renderer draws:
// no skin triangle cuts through a tooth, the mandible or the skull (exact triangle
// against triangle tests), no skin node lies inside a tooth crown, and the skin keeps
// clear of the lower molars. The same check on the chord blend, the model before the
// fix, fails: so it can.

#include "jawsim/face/face_skin.hpp"
#include "jawsim/lattice/blend_frames.hpp"
#include "jawsim/render/face_renderer.hpp"
#include "jawsim/run/simulation.hpp"
#include "jawsim/scene/scene.hpp"

#include "former_eat_integrator.hpp"
#include "test_render_support.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <string>
#include <unordered_map>
#include <vector>

namespace jawsim {
namespace {

using nlohmann::json;

const std::string kAssets = JAWSIM_SOURCE_ASSETS;

// Segment pq against triangle abc (Moller and Trumbore 1997): true when it crosses the
// triangle's interior. Coplanar contact (measure zero here) counts as no crossing.
bool segment_crosses_triangle(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b,
                              const Vec3& c) {
  const Vec3 d = q - p, e1 = b - a, e2 = c - a;
  const Vec3 h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-18) return false;
  const Vec3 s = p - a;
  const double u = s.dot(h) / det;
  if (u < 0.0 || u > 1.0) return false;
  const Vec3 qv = s.cross(e1);
  const double v = d.dot(qv) / det;
  if (v < 0.0 || u + v > 1.0) return false;
  const double t = e2.dot(qv) / det;
  return t >= 0.0 && t <= 1.0;
}

// Two triangles intersect exactly when an edge of one crosses the other.
bool triangles_intersect(const std::array<Vec3, 3>& A, const std::array<Vec3, 3>& B) {
  for (int k = 0; k < 3; ++k) {
    if (segment_crosses_triangle(A[k], A[(k + 1) % 3], B[0], B[1], B[2])) return true;
    if (segment_crosses_triangle(B[k], B[(k + 1) % 3], A[0], A[1], A[2])) return true;
  }
  return false;
}

// Triangles of rigid meshes at one pose in a uniform grid of their bounding boxes, so a
// skin triangle is tested against the few near it.
class Obstacles {
 public:
  static constexpr double kCell = 0.004;  // m

  void add(const std::vector<TriangleMesh>& meshes, const Iso3& X_WB) {
    for (const TriangleMesh& m : meshes) {
      for (const auto& t : m.triangles) {
        const std::array<Vec3, 3> tri{X_WB * m.vertices[t[0]], X_WB * m.vertices[t[1]],
                                      X_WB * m.vertices[t[2]]};
        const int id = static_cast<int>(tris_.size());
        tris_.push_back(tri);
        for_cells(tri, [&](long long key) { grid_[key].push_back(id); });
      }
    }
  }

  /// Whether triangle `tri` intersects any obstacle triangle.
  bool hits(const std::array<Vec3, 3>& tri) const {
    bool hit = false;
    for_cells(tri, [&](long long key) {
      if (hit) return;
      const auto it = grid_.find(key);
      if (it == grid_.end()) return;
      for (int id : it->second) {
        if (triangles_intersect(tri, tris_[id])) {
          hit = true;
          return;
        }
      }
    });
    return hit;
  }

 private:
  template <class F>
  static void for_cells(const std::array<Vec3, 3>& tri, F&& f) {
    Eigen::AlignedBox3d box;
    for (const Vec3& p : tri) box.extend(p);
    const Eigen::Vector3i lo = (box.min() / kCell).array().floor().cast<int>();
    const Eigen::Vector3i hi = (box.max() / kCell).array().floor().cast<int>();
    for (int i = lo.x(); i <= hi.x(); ++i)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int k = lo.z(); k <= hi.z(); ++k)
          f((static_cast<long long>(i + 1000) * 2048 + (j + 1000)) * 2048 + (k + 1000));
  }

  std::vector<std::array<Vec3, 3>> tris_;
  std::unordered_map<long long, std::vector<int>> grid_;
};

// Skin triangles that cut through an obstacle; the rest centroids of the first eight
// go to `at_W` when given (to say where the skin fails).
int skin_triangles_through(const SkinState& skin, const std::vector<std::array<int, 3>>& triangles,
                           const Obstacles& obstacles, const SkinState* rest = nullptr,
                           std::vector<Vec3>* at_W = nullptr) {
  int count = 0;
  for (const auto& t : triangles) {
    const bool hit = obstacles.hits({skin.x(t[0]), skin.x(t[1]), skin.x(t[2])});
    count += hit;
    if (hit && rest && at_W && at_W->size() < 8)
      at_W->push_back((rest->x(t[0]) + rest->x(t[1]) + rest->x(t[2])) / 3.0);
  }
  return count;
}

// Distance of a point to a closed convex hull (0 inside), by the nearest of its triangles.
double distance_to_hull(const Vec3& p, const TriangleMesh& hull, const Iso3& X_WB) {
  bool inside = true;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : hull.triangles) {
    const Vec3 a = X_WB * hull.vertices[t[0]], b = X_WB * hull.vertices[t[1]],
               c = X_WB * hull.vertices[t[2]];
    if ((p - a).dot((b - a).cross(c - a)) > 0.0) inside = false;
    // Nearest point of the triangle (Ericson 5.1.5, by regions).
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    Vec3 q;
    const Vec3 bp = p - b, cp = p - c;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp), d5 = ab.dot(cp), d6 = ac.dot(cp);
    const double va = d3 * d6 - d5 * d4, vb = d5 * d2 - d1 * d6, vc = d1 * d4 - d3 * d2;
    if (d1 <= 0 && d2 <= 0)
      q = a;
    else if (d3 >= 0 && d4 <= d3)
      q = b;
    else if (d6 >= 0 && d5 <= d6)
      q = c;
    else if (vc <= 0 && d1 >= 0 && d3 <= 0)
      q = a + d1 / (d1 - d3) * ab;
    else if (vb <= 0 && d2 >= 0 && d6 <= 0)
      q = a + d2 / (d2 - d6) * ac;
    else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
      q = b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
    else
      q = a + ab * (vb / (va + vb + vc)) + ac * (vc / (va + vb + vc));
    best = std::min(best, (p - q).norm());
  }
  return inside ? 0.0 : best;
}

struct Recorder final : FrameSink {
  SkinState last;
  Iso3 X_WM = Iso3::Identity();
  double opening_rad = 0.0;
  void on_frame(int, const SkinState& s) override { last = s; }
  void on_bodies(int, const AllBodyKinematics& b) override {
    X_WM = b[static_cast<int>(BodyId::kMandible)].X_WB;
  }
  void on_jaw(int, const JawFrame& f) override { opening_rad = f.q.rot_x_rad; }
};

json load_json(const std::string& file) {
  std::ifstream in(file);
  return json::parse(in);
}

std::vector<Vec3> node_positions(const SkinState& s) {
  std::vector<Vec3> p(static_cast<std::size_t>(s.node_count()));
  for (int i = 0; i < s.node_count(); ++i) p[i] = s.x(i);
  return p;
}

// Skin nodes inside a tooth crown (each crown a convex hull: inside every face plane).
int nodes_inside_teeth(const std::vector<Vec3>& nodes, const std::vector<TriangleMesh>& teeth,
                       const Iso3& X_WB) {
  int inside = 0;
  for (const TriangleMesh& tooth : teeth) {
    std::vector<Vec3> v;
    for (const Vec3& p : tooth.vertices) v.push_back(X_WB * p);
    for (const Vec3& x : nodes) {
      bool in = true;
      for (const auto& t : tooth.triangles) {
        const Vec3 n = (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]);
        if ((x - v[t[0]]).dot(n) > 0.0) {
          in = false;
          break;
        }
      }
      inside += in;
    }
  }
  return inside;
}

// What the skin does at full gape: skin triangles that cut through each set of rigid
// meshes, skin nodes inside a tooth, and the nearest skin node to a lower molar.
struct OpenMouth {
  double opening_rad = 0.0;
  int through_upper_teeth = 0, through_lower_teeth = 0, through_mandible = 0, through_skull = 0;
  int nodes_in_teeth = 0;
  double molar_clearance_m = 0.0;
  double simulate_s = 0.0, check_s = 0.0;
  // Edge strains |l / l0 - 1| of the outer layer's edge springs.
  double max_strain = 0.0;
  double share_above_30 = 0.0, share_above_50 = 0.0;  // fractions of all edges
  Vec3 p_max_strain_W = Vec3::Zero();                 // middle of the most strained edge
  std::array<int, 2> worst_edge{0, 0};                // its nodes
  int inverted = 0;                                   // triangles turned over
  std::vector<Vec3> inverted_at_W;                    // their rest centroids (the first 8)
  std::vector<Vec3> through_mandible_at_W;            // same, for triangles through the jaw
  double upper_face_motion_m = 0.0;                   // largest motion of a node above the eyes
  Vec3 p_upper_face_motion_W = Vec3::Zero();          // that node's rest position
  // The mouth corners (the two nodes nearest a corner, one per side), at rest and open.
  std::array<Vec3, 2> corner0_W{Vec3::Zero(), Vec3::Zero()}, corner_W{Vec3::Zero(), Vec3::Zero()};
  // The lips' edges at the midline (the slit's nodes nearest x = 0, upper and lower row),
  // at rest and open, and the incisal tips: the lowest point of the upper central
  // incisors, the highest of the lower ones (at the open pose).
  Vec3 upper_lip0_W = Vec3::Zero(), upper_lip_W = Vec3::Zero();
  Vec3 lower_lip0_W = Vec3::Zero(), lower_lip_W = Vec3::Zero();
  double upper_incisor_tip_y_m = 0.0, lower_incisor_tip_y_m = 0.0;
  long teeth_pixels = 0;  // teeth visible in the front view (480 x 360) at full gape
};

// Pixels of the default front view (480 x 360) where teeth show: where a render with the
// teeth differs from one without.
long visible_teeth_pixels(const Scene& scene, const SkinState& s, const Iso3& X_WM) {
  const JawGeometry& g = *scene.jaw->geometry;
  render::FaceBones bones{g.skull, g.upper_teeth, g.mandible, g.lower_teeth, {}};
  render::FaceRenderOptions with;
  render::FaceRenderOptions without = with;
  without.show_teeth = false;
  render::FaceRenderer a(bones, render::skin_geometry(*scene.face), with);
  render::FaceRenderer b(bones, render::skin_geometry(*scene.face), without);
  return render::testing::differing_pixels(a.render(s.x_W, X_WM), b.render(s.x_W, X_WM));
}

// The corners: on each side (x < 0, x > 0) the node nearest a mouth corner.
std::array<int, 2> corner_nodes(const FaceSkin& face) {
  std::array<int, 2> best{-1, -1};
  for (int i = 0; i < face.model.node_count(); ++i) {
    const int side = face.initial.x(i).x() > 0.0 ? 1 : 0;
    if (best[side] < 0 || face.corner_distance_m[i] < face.corner_distance_m[best[side]]) {
      best[side] = i;
    }
  }
  return best;
}

// The mouth slit's nodes nearest the midline: the upper lip's edge (the row 0.1 mm above
// the slit's height) and the lower lip's (0.1 mm below). Slit nodes are those on a
// boundary edge within 2 mm of the corners' height and between them.
std::array<int, 2> midline_lip_nodes(const FaceSkin& face) {
  std::unordered_map<long long, int> uses;
  const long long n = face.model.node_count();
  for (const auto& t : face.triangles) {
    for (int k = 0; k < 3; ++k) {
      const long long a = std::min(t[k], t[(k + 1) % 3]), b = std::max(t[k], t[(k + 1) % 3]);
      ++uses[a * n + b];
    }
  }
  const std::array<int, 2> c = corner_nodes(face);
  const double y_slit = face.initial.x(c[0]).y();
  const double half_width = std::abs(face.initial.x(c[0]).x());
  std::array<int, 2> best{-1, -1};
  for (const auto& [key, count] : uses) {
    if (count != 1) continue;
    for (const long long i : {key / n, key % n}) {
      const Vec3 p = face.initial.x(static_cast<int>(i));
      if (std::abs(p.y() - y_slit) > 2e-3 || std::abs(p.x()) > half_width) continue;
      const int row = p.y() > y_slit ? 0 : 1;
      if (best[row] < 0 || std::abs(p.x()) < std::abs(face.initial.x(best[row]).x())) {
        best[row] = static_cast<int>(i);
      }
    }
  }
  EXPECT_GE(best[0], 0);
  EXPECT_GE(best[1], 0);
  return best;
}

// Strains, inversions, the upper face's motion and the corners, from rest to `s`. A
// triangle is turned over when its normal has a negative component along the normal
// it would have if carried rigidly by the blend frame of its mean weight.
void measure_skin(const FaceSkin& face, const SkinState& s, const Iso3& X_WM, OpenMouth& o) {
  const SkinState& s0 = face.initial;
  int above30 = 0, above50 = 0;
  for (int k = 0; k < face.edge_springs; ++k) {
    const Spring& sp = face.model.springs[k];
    const double e = std::abs((s.x(sp.a) - s.x(sp.b)).norm() / sp.rest_m - 1.0);
    above30 += e > 0.3;
    above50 += e > 0.5;
    if (e > o.max_strain) {
      o.max_strain = e;
      o.p_max_strain_W = 0.5 * (s0.x(sp.a) + s0.x(sp.b));
      o.worst_edge = {sp.a, sp.b};
    }
  }
  o.share_above_30 = static_cast<double>(above30) / face.edge_springs;
  o.share_above_50 = static_cast<double>(above50) / face.edge_springs;
  for (const auto& t : face.triangles) {
    auto normal = [&](const SkinState& q) {
      return Vec3((q.x(t[1]) - q.x(t[0])).cross(q.x(t[2]) - q.x(t[0])));
    };
    const double w =
        (face.mandible_weight[t[0]] + face.mandible_weight[t[1]] + face.mandible_weight[t[2]]) /
        3.0;
    const Vec3 expected = blend_pose(X_WM, w, Vec3::Zero()).linear() * normal(s0);
    const bool turned = normal(s).dot(expected) <= 0.0;
    o.inverted += turned;
    if (turned && o.inverted_at_W.size() < 8)
      o.inverted_at_W.push_back((s0.x(t[0]) + s0.x(t[1]) + s0.x(t[2])) / 3.0);
  }
  // Above the eyes: above the brows' lower edge, y > 4.5 cm (the eyes sit at y = 3 cm).
  for (int i = 0; i < s.node_count(); ++i) {
    if (s0.x(i).y() > 0.045 && (s.x(i) - s0.x(i)).norm() > o.upper_face_motion_m) {
      o.upper_face_motion_m = (s.x(i) - s0.x(i)).norm();
      o.p_upper_face_motion_W = s0.x(i);
    }
  }
  const std::array<int, 2> c = corner_nodes(face);
  for (int k = 0; k < 2; ++k) {
    o.corner0_W[k] = s0.x(c[k]);
    o.corner_W[k] = s.x(c[k]);
  }
  const std::array<int, 2> lips = midline_lip_nodes(face);
  o.upper_lip0_W = s0.x(lips[0]);
  o.upper_lip_W = s.x(lips[0]);
  o.lower_lip0_W = s0.x(lips[1]);
  o.lower_lip_W = s.x(lips[1]);
}

// eat.json made short: the 38 deg gape with condylar glide reached at 0.5 s instead of
// 1.0 s and held to 0.7 s, so the skin has settled at full gape; the skin's blend path
// as given.
// corner_radius_m < 0: the scene's own value; mesh empty: the scene's face mesh, else a
// path relative to the scene file.
// eat.json's face before it became the closed head (issue 15, eighth pass): face.glb
// with the harmonic field (README "Mouth corners"), the keys chew.json used until it too
// moved to the head (head_coarse.glb). A
// null erases a key of eat.json's.
json former_face_keys() {
  return {{"mesh", "../meshes/face.glb"},
          {"eyes", nullptr},
          {"bend_ks", 6},
          {"anchor_area_m2", nullptr},
          {"harmonic_lower_w", 0.6},
          {"lip_weights", {0.1, 0.4, 0.6}},
          {"corner_radius_m", 0.03},
          {"submental_frames", nullptr},
          {"neck_scale", nullptr},
          {"neck_top_m", nullptr},
          {"neck_bottom_m", nullptr},
          {"bone_contact", nullptr}};
}

// Each key of `keys` set in `face`, or erased when null.
void merge_face_keys(json& face, const json& keys) {
  for (const auto& [key, value] : keys.items()) {
    if (value.is_null()) {
      face.erase(key);
    } else {
      face[key] = value;
    }
  }
}

// The former face keys with `more` on top.
json former_face_keys(const json& more) {
  json keys = former_face_keys();
  for (const auto& [key, value] : more.items()) keys[key] = value;
  return keys;
}

// eat.json's face keys before issue 15's harmonic setting (the band field with the
// corner region), for the variants measured with it.
json former_band_keys() {
  return former_face_keys({{"blend_field", "band"},
                           {"anchor_ks", 4},
                           {"corner_radius_m", 0.04},
                           {"modiolus_radius_m", 0.0}});
}

// scene_integrator: eat.json's own integrator (BDF2 at 1/60 s) instead of the former RK4 at
// 0.5 ms with sleeping; dt_s > 0 replaces its step (the head's variants before the eighth
// pass were measured at 1/60 s).
OpenMouth open_mouth(BlendPath path, double corner_radius_m = -1.0, const std::string& mesh = "",
                     const json& face_keys = json::object(), bool scene_integrator = false,
                     double dt_s = 0.0) {
  const std::string eat = kAssets + "/scenes/eat.json";
  json j = load_json(eat);
  j["duration_s"] = 0.7;
  j["fps"] = 10;
  j["jaw"]["motion"]["open_close"]["start_s"] = 0.05;
  j["jaw"]["motion"]["open_close"]["open_s"] = 0.45;
  j["skin"]["face"]["blend_path"] = path == BlendPath::kArc ? "arc" : "chord";
  // The variants' figures were measured with eat.json's former explicit setting, RK4 at
  // 0.5 ms with sleeping, kept for them: on the chord blend (skin crushed into the jaw),
  // on the head and on the harmonic field's first pins (folded skin) BDF2 at eat.json's
  // 1/60 s fixed step stops with a Newton iteration that does not converge (see the
  // README's implicit section). eat.json's own setting runs on its own integrator.
  if (std::getenv("JAWSIM_OPEN_MOUTH_SCENE_INTEGRATOR")) scene_integrator = true;  // experiments
  if (!scene_integrator) j["integrator"] = testing::former_eat_integrator();
  merge_face_keys(j["skin"]["face"], face_keys);
  if (corner_radius_m >= 0.0) j["skin"]["face"]["corner_radius_m"] = corner_radius_m;
  if (!mesh.empty()) j["skin"]["face"]["mesh"] = mesh;
  if (const char* extra = std::getenv("JAWSIM_OPEN_MOUTH_FACE_KEYS")) {  // experiments
    merge_face_keys(j["skin"]["face"], json::parse(extra));
  }
  if (scene_integrator && dt_s > 0.0) j["integrator"]["dt_s"] = dt_s;
  // The former keys' variants on eat.json's integrator were measured on CHOLMOD, eat.json's
  // solver until session 17. On CG (eat.json's "auto" on the head), the head's variant with
  // translating frames stops converging at t = 0.4 s and the one with bone contact at
  // 0.6 s: the former keys' skin cuts deep into the mandible there, and CHOLMOD's exact
  // solves take what CG's inexact ones do not.
  if (scene_integrator && !face_keys.empty()) j["integrator"]["linear_solver"] = "cholmod";
  const Scene scene = parse_scene(j.dump(), eat);
  Recorder rec;
  const auto t0 = std::chrono::steady_clock::now();
  const SimulationResult r = simulate(scene, &rec);
  const auto t1 = std::chrono::steady_clock::now();
  EXPECT_TRUE(r.outcome.ok()) << r.outcome.reason;

  OpenMouth o;
  o.opening_rad = rec.opening_rad;
  const JawGeometry& g = *scene.jaw->geometry;
  Obstacles upper, lower, jaw, skull;
  upper.add(g.upper_teeth, Iso3::Identity());
  lower.add(g.lower_teeth, rec.X_WM);
  jaw.add(g.mandible, rec.X_WM);
  skull.add(g.skull, Iso3::Identity());
  const auto& tris = scene.face->triangles;
  o.through_upper_teeth = skin_triangles_through(rec.last, tris, upper);
  o.through_lower_teeth = skin_triangles_through(rec.last, tris, lower);
  o.through_mandible =
      skin_triangles_through(rec.last, tris, jaw, &scene.initial, &o.through_mandible_at_W);
  o.through_skull = skin_triangles_through(rec.last, tris, skull);
  o.molar_clearance_m = std::numeric_limits<double>::infinity();
  for (const TriangleMesh& tooth : g.lower_teeth) {
    if (tooth.name.find("_M") == std::string::npos) continue;  // lower_[LR]_M1, _M2
    for (int i = 0; i < rec.last.node_count(); ++i) {
      o.molar_clearance_m =
          std::min(o.molar_clearance_m, distance_to_hull(rec.last.x(i), tooth, rec.X_WM));
    }
  }
  const std::vector<Vec3> nodes = node_positions(rec.last);
  o.nodes_in_teeth = nodes_inside_teeth(nodes, g.upper_teeth, Iso3::Identity()) +
                     nodes_inside_teeth(nodes, g.lower_teeth, rec.X_WM);
  const auto t2 = std::chrono::steady_clock::now();
  measure_skin(*scene.face, rec.last, rec.X_WM, o);
  o.teeth_pixels = visible_teeth_pixels(scene, rec.last, rec.X_WM);
  o.upper_incisor_tip_y_m = std::numeric_limits<double>::infinity();
  o.lower_incisor_tip_y_m = -std::numeric_limits<double>::infinity();
  for (const TriangleMesh& tooth : g.upper_teeth) {
    if (tooth.name.find("_I1") == std::string::npos) continue;
    for (const Vec3& v : tooth.vertices)
      o.upper_incisor_tip_y_m = std::min(o.upper_incisor_tip_y_m, v.y());
  }
  for (const TriangleMesh& tooth : g.lower_teeth) {
    if (tooth.name.find("_I1") == std::string::npos) continue;
    for (const Vec3& v : tooth.vertices)
      o.lower_incisor_tip_y_m = std::max(o.lower_incisor_tip_y_m, (rec.X_WM * v).y());
  }
  if (const char* dump = std::getenv("JAWSIM_OPEN_MOUTH_DUMP")) {  // experiments: per node
    std::FILE* f = std::fopen(dump, "w");
    if (f) {
      std::fprintf(f, "node,x0,y0,z0,w,corner_m,parting_m,x,y,z\n");
      for (int i = 0; i < rec.last.node_count(); ++i) {
        const Vec3 a = scene.initial.x(i), b = rec.last.x(i);
        std::fprintf(f, "%d,%.6f,%.6f,%.6f,%.5f,%.6f,%.6f,%.6f,%.6f,%.6f\n", i, a.x(), a.y(), a.z(),
                     scene.face->mandible_weight[i], scene.face->corner_distance_m[i],
                     scene.face->parting_distance_m[i], b.x(), b.y(), b.z());
      }
      std::fclose(f);
    }
    if (std::FILE* e = std::fopen((std::string(dump) + ".edges").c_str(), "w")) {
      std::fprintf(e, "a,b,strain\n");
      for (int k = 0; k < scene.face->edge_springs; ++k) {
        const Spring& sp = scene.face->model.springs[k];
        std::fprintf(e, "%d,%d,%.5f\n", sp.a, sp.b,
                     (rec.last.x(sp.a) - rec.last.x(sp.b)).norm() / sp.rest_m - 1.0);
      }
      std::fclose(e);
    }
    if (std::FILE* f3 = std::fopen((std::string(dump) + ".tris").c_str(), "w")) {
      std::fprintf(f3, "a,b,c,cos_turn\n");  // cosine of the normal's turn from its expected
      for (const auto& t : scene.face->triangles) {
        auto normal = [&](const SkinState& q) {
          return Vec3((q.x(t[1]) - q.x(t[0])).cross(q.x(t[2]) - q.x(t[0])));
        };
        const double w = (scene.face->mandible_weight[t[0]] + scene.face->mandible_weight[t[1]] +
                          scene.face->mandible_weight[t[2]]) /
                         3.0;
        const Vec3 expected =
            blend_pose(rec.X_WM, w, Vec3::Zero()).linear() * normal(scene.initial);
        std::fprintf(f3, "%d,%d,%d,%.5f\n", t[0], t[1], t[2],
                     normal(rec.last).normalized().dot(expected.normalized()));
      }
      std::fclose(f3);
    }
  }
  o.simulate_s = std::chrono::duration<double>(t1 - t0).count();
  o.check_s = std::chrono::duration<double>(t2 - t1).count();
  std::printf(
      "%s, full gape %.1f deg: skin triangles through upper teeth %d, lower teeth %d, "
      "mandible %d, skull %d; skin nodes inside teeth %d; nearest skin node to a lower molar "
      "%.2f mm (simulated in %.1f s, checked in %.1f s)\n",
      path == BlendPath::kArc ? "arc" : "chord", o.opening_rad * 180 / M_PI, o.through_upper_teeth,
      o.through_lower_teeth, o.through_mandible, o.through_skull, o.nodes_in_teeth,
      o.molar_clearance_m * 1e3, o.simulate_s, o.check_s);
  std::printf(
      "  edge strain: largest %.2f at (%.1f, %.1f, %.1f) mm, %.2f %% of %d edges above 0.3, "
      "%.2f %% above 0.5; %d triangles inverted; upper face moves %.3f mm; left corner "
      "(%.1f, %.1f, %.1f) -> (%.1f, %.1f, %.1f) mm\n",
      o.max_strain, o.p_max_strain_W.x() * 1e3, o.p_max_strain_W.y() * 1e3,
      o.p_max_strain_W.z() * 1e3, 100 * o.share_above_30, scene.face->edge_springs,
      100 * o.share_above_50, o.inverted, o.upper_face_motion_m * 1e3, o.corner0_W[1].x() * 1e3,
      o.corner0_W[1].y() * 1e3, o.corner0_W[1].z() * 1e3, o.corner_W[1].x() * 1e3,
      o.corner_W[1].y() * 1e3, o.corner_W[1].z() * 1e3);
  std::printf(
      "  midline lips: upper edge y %.1f -> %.1f mm (upper incisal tip %.1f), lower edge y "
      "%.1f -> %.1f mm (lower incisal tip %.1f); %ld teeth pixels in the front view\n",
      o.upper_lip0_W.y() * 1e3, o.upper_lip_W.y() * 1e3, o.upper_incisor_tip_y_m * 1e3,
      o.lower_lip0_W.y() * 1e3, o.lower_lip_W.y() * 1e3, o.lower_incisor_tip_y_m * 1e3,
      o.teeth_pixels);
  for (const Vec3& p : o.inverted_at_W)
    std::printf("  inverted triangle at rest (%.1f, %.1f, %.1f) mm\n", p.x() * 1e3, p.y() * 1e3,
                p.z() * 1e3);
  std::printf("  upper face: largest motion at rest (%.1f, %.1f, %.1f) mm\n",
              o.p_upper_face_motion_W.x() * 1e3, o.p_upper_face_motion_W.y() * 1e3,
              o.p_upper_face_motion_W.z() * 1e3);
  for (const Vec3& p : o.through_mandible_at_W)
    std::printf("  triangle through the mandible, at rest (%.1f, %.1f, %.1f) mm\n", p.x() * 1e3,
                p.y() * 1e3, p.z() * 1e3);
  for (int n : o.worst_edge) {
    std::printf(
        "  most strained edge: node %d, w %.3f, corner distance %.1f mm, (%.1f, %.1f, %.1f) -> "
        "(%.1f, %.1f, %.1f) mm\n",
        n, scene.face->mandible_weight[n], scene.face->corner_distance_m[n] * 1e3,
        scene.initial.x(n).x() * 1e3, scene.initial.x(n).y() * 1e3, scene.initial.x(n).z() * 1e3,
        rec.last.x(n).x() * 1e3, rec.last.x(n).y() * 1e3, rec.last.x(n).z() * 1e3);
  }
  return o;
}

// eat.json as it is (the closed head with the harmonic field, translating and neck
// frames and bone contact; README "The bundled head", eighth pass), on its own
// integrator (BDF2 at 1/60 s). Measured: nothing through teeth or bone, nearest node
// 19.1 mm from a lower molar.
const OpenMouth& open_mouth_eat() {
  static const OpenMouth o = open_mouth(BlendPath::kArc, -1.0, "", json::object(), true);
  return o;
}

// eat.json's face before the head (face.glb, chew.json's former keys), on
// eat.json's integrator at the 1/30 s it had then. Measured: nothing through teeth or bone, nearest
// node 13.9 mm from a lower molar.
const OpenMouth& open_mouth_face() {
  static const OpenMouth o =
      open_mouth(BlendPath::kArc, -1.0, "", former_face_keys(), true, 1.0 / 30.0);
  return o;
}

// The band field with the corner region (eat.json before the harmonic setting), on the
// former RK4 it was measured with.
const OpenMouth& open_mouth_band() {
  static const OpenMouth o = open_mouth(BlendPath::kArc, -1.0, "", former_band_keys());
  return o;
}

// At full gape, no skin triangle through teeth or bone, no node inside a tooth, and the
// nearest node more than 2 mm from a lower molar.
void expect_covers_teeth_and_bone_at_full_gape(const OpenMouth& o) {
  EXPECT_GT(o.opening_rad, 37.0 * M_PI / 180.0);  // full gape
  EXPECT_EQ(o.through_upper_teeth, 0);
  EXPECT_EQ(o.through_lower_teeth, 0);
  EXPECT_EQ(o.through_mandible, 0);
  EXPECT_EQ(o.through_skull, 0);
  EXPECT_EQ(o.nodes_in_teeth, 0);
  EXPECT_GT(o.molar_clearance_m, 2e-3);
}

TEST(FaceOpenMouth, AtFullGapeTheSkinCoversTeethAndJawExceptThroughTheMouth) {
  for (const OpenMouth* p : {&open_mouth_eat(), &open_mouth_face()}) {
    expect_covers_teeth_and_bone_at_full_gape(*p);
  }
}

// The band field (eat.json before the harmonic setting) covers the jaw too: no skin
// triangle through anything, nearest node 5.1 mm from a lower molar (measured).
TEST(FaceOpenMouth, TheFormerBandFieldAlsoCoversTeethAndJaw) {
  const OpenMouth& o = open_mouth_band();
  EXPECT_EQ(o.through_upper_teeth + o.through_lower_teeth + o.through_mandible + o.through_skull,
            0);
  EXPECT_EQ(o.nodes_in_teeth, 0);
  EXPECT_GT(o.molar_clearance_m, 2e-3);
}

// The check can fail: the same scene with the inner layer blended on the chord shows
// the jaw through the cheeks (measured on the band field: 108 skin triangles through the
// upper teeth, 172 through the mandible, 28 skin nodes inside teeth).
TEST(FaceOpenMouth, TheChordBlendShowsTheJawThroughTheCheeks) {
  const OpenMouth o = open_mouth(BlendPath::kChord, -1.0, "", former_band_keys());
  EXPECT_GT(o.through_upper_teeth + o.through_mandible, 50);
  EXPECT_GT(o.nodes_in_teeth, 0);
}

// The bundled closed head (head.glb) at the same gape, with the band field it was
// measured with (eat_head.json's keys). Its lower region reaches under the chin to 90 %
// of the way down the neck rows toward the cut (tapering off toward the rami), so the
// skin under the chin follows the mandible instead of staying with the neck, and the
// skin over the jaw joint is 5 mm thicker where the condyle glides forward onto the
// eminence. Before (parting along the jaw line, thin skin over the joint; measured): 218
// skin triangles through the mandible, 16 through the lower teeth, 2 skin nodes inside
// teeth. Not yet the default face: the skin behind the rami and under the jaw is
// compressed by the swinging mandible and folds (557 triangles turned over, README), and
// the back of the scalp sags 2.7 mm under gravity. (eat.json's harmonic setting on the
// head, measured with its 8 x modiolus: 106 triangles through the mandible, 45 turned
// over, the scalp 2.4 mm.)
TEST(FaceOpenMouth, OnTheHeadAtFullGapeNoSkinTriangleCutsTeethOrBone) {
  const OpenMouth o = open_mouth(BlendPath::kArc, -1.0, "../meshes/head.glb", former_band_keys());
  expect_covers_teeth_and_bone_at_full_gape(o);
}

// The head's scalp and occiput have cells up to 4 x the face's, so with every anchor at
// anchor_ks their gravity sag is 4 x the face's: 2.42 mm at the back of the head
// (measured, rest (0, 47.6, -111.0) mm) on eat.json's own keys and integrator (BDF2 at
// 1/60 s), against issue 15's < 1 mm above the eyes. Anchors in proportion to the node's
// area above 25 mm^2 (the face's nodes are 19 mm^2 in the median: it keeps its
// anchors) hold the sag at the face's level: measured 0.69 mm. The same run gives the
// head's other figures on eat.json's keys (README "The bundled head"): 107 triangles
// through the mandible under the chin, 43 turned over at the neck cut behind the rami,
// largest strain 0.62; so the head is not yet the default face.
// (The fifth to seventh passes' runs below: the head on eat.json's former face keys,
// former_face_keys, at the 1/60 s they were measured with.)
// The head on eat.json's former keys with area anchors: one run shared by the tests below.
const OpenMouth& open_mouth_head_eat() {
  static const OpenMouth o =
      open_mouth(BlendPath::kArc, -1.0, "../meshes/head.glb",
                 former_face_keys({{"anchor_area_m2", 2.5e-5}}), true, 1.0 / 60.0);
  return o;
}

TEST(FaceOpenMouth, OnTheHeadAnchorsInProportionToAreaHoldTheScalpWithinAMillimetre) {
  const std::string head = "../meshes/head.glb";
  const OpenMouth& scaled = open_mouth_head_eat();
  EXPECT_GT(scaled.opening_rad, 37.0 * M_PI / 180.0);
  EXPECT_LT(scaled.upper_face_motion_m, 1e-3);
  const OpenMouth plain =
      open_mouth(BlendPath::kArc, -1.0, head, former_face_keys(), true, 1.0 / 60.0);
  EXPECT_GT(plain.upper_face_motion_m, 2e-3);  // the check can fail
}

// Translating frames under the mandible (submental_frames "translate", README "The
// bundled head", sixth pass): the skin under the chin follows the chin point's
// displacement in proportion to w instead of turning about the hinge, so it lags the
// mandible's lower border less. Measured on eat.json's keys with area anchors: triangles
// through the mandible 107 -> 68, largest strain 0.62 -> 0.50 (the submental edge was
// the most strained), turned over 43 -> 48 (the folds at the neck's cut behind the
// angles of the jaw, which the ramus swings back into, stay: no frame can move that
// skin out of the bone's way; contact would).
// The head on eat.json's keys with area anchors and translating frames: one run shared.
const OpenMouth& open_mouth_head_translate() {
  static const OpenMouth o =
      open_mouth(BlendPath::kArc, -1.0, "../meshes/head.glb",
                 former_face_keys({{"anchor_area_m2", 2.5e-5}, {"submental_frames", "translate"}}),
                 true, 1.0 / 60.0);
  return o;
}

TEST(FaceOpenMouth, OnTheHeadTranslatingSubmentalFramesCutTheMandibleLess) {
  const OpenMouth& turn = open_mouth_head_eat();
  const OpenMouth& translate = open_mouth_head_translate();
  EXPECT_GT(translate.opening_rad, 37.0 * M_PI / 180.0);
  EXPECT_GT(turn.through_mandible, 90);  // the check can fail
  EXPECT_LT(translate.through_mandible, 0.75 * turn.through_mandible);
  EXPECT_LE(translate.max_strain, 0.55);
  EXPECT_GT(turn.max_strain, 0.6);
  EXPECT_LE(translate.share_above_30, 0.01);
  EXPECT_LT(translate.upper_face_motion_m, 1e-3);
  EXPECT_EQ(translate.through_upper_teeth + translate.through_lower_teeth, 0);
}

// Skin-bone contact (skin.face.bone_contact, README "The bundled head", seventh pass):
// the submental skin that the mandible's lower border passed through (68 triangles on
// the translating frames alone) is pushed out of the bone's convex pieces and slides
// over it: no triangle through the mandible, with the strain, the upper face and the
// teeth as they were. Measured: 0 through the mandible, largest strain 0.51, 0.57 % of
// the edges above 0.3, 0.69 mm above the eyes. What it does not remove: the folds at
// the neck's cut behind the angles of the jaw and under the chin (54 turned over
// against 48), which the blend frames make, not the bone.
TEST(FaceOpenMouth, OnTheHeadBoneContactKeepsTheSkinOutOfTheMandible) {
  const OpenMouth& translate = open_mouth_head_translate();
  const OpenMouth contact = open_mouth(BlendPath::kArc, -1.0, "../meshes/head.glb",
                                       former_face_keys({{"anchor_area_m2", 2.5e-5},
                                                         {"submental_frames", "translate"},
                                                         {"bone_contact", {{"ks_N_m", 2000}}}}),
                                       true, 1.0 / 60.0);
  EXPECT_GT(contact.opening_rad, 37.0 * M_PI / 180.0);
  EXPECT_GT(translate.through_mandible, 30);  // the check can fail
  EXPECT_EQ(contact.through_mandible, 0);
  EXPECT_EQ(contact.through_upper_teeth + contact.through_lower_teeth + contact.through_skull, 0);
  EXPECT_EQ(contact.nodes_in_teeth, 0);
  EXPECT_LE(contact.max_strain, 0.6);
  EXPECT_LE(contact.share_above_30, 0.02);
  EXPECT_LT(contact.upper_face_motion_m, 1e-3);
  EXPECT_LT(contact.inverted, translate.inverted + 10);  // not more folds than before
}

// Issue 15's goals at eat.json's widest opening, on eat.json's own setting (the closed
// head: harmonic field with the lips' and the chin's pins and the modiolus, README
// "Mouth corners"; area anchors, translating and neck frames, bone contact, README "The
// bundled head", eighth pass), and on its former face (face.glb, chew.json's former keys): no
// edge strained more than 0.6, at most 2 % of the edges more than 0.3, no triangle
// turned over, the face above the eyes within 1 mm, and each corner moving inward
// (toward the midline) and down. Measured on the head, with the upper lip lifted
// (session 13): 0.48, 0.05 %, 0, 0.65 mm; left corner (24.7, -35.0, 80.7) -> (21.1,
// -46.2, 77.1) mm; on face.glb: 0.56, 1.22 %, 0, 0.77 mm, (22.1, -53.4, 74.3) mm.
TEST(FaceOpenMouth, AtFullGapeTheMouthCornersStretchLikeSkin) {
  for (const OpenMouth* p : {&open_mouth_eat(), &open_mouth_face()}) {
    const OpenMouth& o = *p;
    EXPECT_GT(o.opening_rad, 37.0 * M_PI / 180.0);
    EXPECT_LE(o.max_strain, 0.6);
    EXPECT_LE(o.share_above_30, 0.02);
    EXPECT_EQ(o.inverted, 0);
    EXPECT_LT(o.upper_face_motion_m, 1e-3);
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT(std::abs(o.corner_W[k].x()), std::abs(o.corner0_W[k].x()) - 1e-3) << "side " << k;
      EXPECT_LT(o.corner_W[k].y(), o.corner0_W[k].y() - 5e-3) << "side " << k;
    }
  }
}

// Issue 15, teeth through the open mouth: at eat.json's full gape the upper lip's edge
// at the midline is above the upper central incisors' tips, and teeth show in the front
// view (measured: edge 9.4 mm above the tips, 137 teeth pixels at 480 x 360). Without
// the lift (the upper lip's weight 0.1 on the corner's former 30 mm ramp, the setting
// before) the lip hangs 7.1 mm below the tips and no tooth pixel shows: the check can
// fail.
TEST(FaceOpenMouth, AtFullGapeTheUpperLipRisesOffTheIncisors) {
  const OpenMouth& o = open_mouth_eat();
  EXPECT_GT(o.opening_rad, 37.0 * M_PI / 180.0);
  EXPECT_GT(o.upper_lip_W.y(), o.upper_incisor_tip_y_m + 3e-3);
  EXPECT_GT(o.upper_lip_W.y(), o.upper_lip0_W.y());  // the lip rises as the mouth opens
  EXPECT_GT(o.teeth_pixels, 60);
  const OpenMouth hanging =
      open_mouth(BlendPath::kArc, 0.03, "", {{"lip_weights", {0.1, 0.4, 0.4}}}, true);
  EXPECT_LT(hanging.upper_lip_W.y(), hanging.upper_incisor_tip_y_m);
  EXPECT_EQ(hanging.teeth_pixels, 0);
}

// The neck frames are what removes the head's last folds (README "The bundled head",
// eighth pass): eat.json without them (the throat's skin carried back with the chin
// closes up against the side of the neck, held by the skull) turns triangles over at
// the neck's cut behind the angles of the jaw (measured: 16, rest (+-51, -111, 5) mm),
// with nothing else of the goals lost.
TEST(FaceOpenMouth, OnTheHeadWithoutTheNeckFramesTheNecksCutFolds) {
  const OpenMouth o = open_mouth(
      BlendPath::kArc, -1.0, "",
      {{"neck_scale", nullptr}, {"neck_top_m", nullptr}, {"neck_bottom_m", nullptr}}, true);
  EXPECT_GT(o.opening_rad, 37.0 * M_PI / 180.0);
  EXPECT_GT(o.inverted, 5);
  EXPECT_EQ(open_mouth_eat().inverted, 0);
  bool at_the_cut = false;  // where: the neck's rows above the cut (y < -0.09 m at rest)
  for (const Vec3& p : o.inverted_at_W) at_the_cut = at_the_cut || p.y() < -0.09;
  EXPECT_TRUE(at_the_cut);
}

// The strain checks can fail: the band field (eat.json's former setting) spans the
// jaw's travel in the band across the cheeks and tears at the corners (measured: largest
// strain 1.50, 8.1 % of the edges above 0.3).
TEST(FaceOpenMouth, TheBandFieldStretchesTheCheeksAndCorners) {
  const OpenMouth& o = open_mouth_band();
  EXPECT_GT(o.max_strain, 1.0);
  EXPECT_GT(o.share_above_30, 0.05);
}

// The fold check can fail: the harmonic field's first pins (lips 0 / 1/2 / 1 with a
// 0.05 m ramp, no chin pin, no modiolus) leave the chin at w 0.44 under a lower lip at
// 0.8, and the lip rolls over the skin below it (measured: 28 triangles turned over,
// under the lower lip, y about -46 mm), though the stretch is spread (largest 0.91,
// 1.58 % of the edges above 0.3).
TEST(FaceOpenMouth, WithoutTheChinPinTheLowerLipFolds) {
  json keys = former_band_keys();
  keys["blend_field"] = "harmonic";
  keys["harmonic_upper_m"] = 0.045;
  keys["harmonic_lower_m"] = 0.1;
  keys["harmonic_lower_w"] = 1.0;
  keys["lip_weights"] = {0.0, 0.5, 1.0};
  const OpenMouth o = open_mouth(BlendPath::kArc, 0.05, "", keys);
  EXPECT_GT(o.inverted, 5);
  EXPECT_LT(o.share_above_30, 0.02);
}

// chew.json as it is (eat.json's harmonic face keys and the lip seal, on its own
// integrator) on its coarse head: the largest distance between sealed lip vertices
// over the whole run, the largest opening, and the most skin triangles through the
// mandible, the teeth or the skull in any frame. face_keys as open_mouth's (null: erased).
struct ChewRun {
  double gap_m = 0.0, opening_rad = 0.0;
  int through_bone_or_teeth = 0;
};

ChewRun run_chew(double lip_seal_ks, double duration_s = -1.0,
                 const json& face_keys = json::object()) {
  const std::string chew = kAssets + "/scenes/chew.json";
  json j = load_json(chew);
  if (duration_s > 0.0) j["duration_s"] = duration_s;
  if (lip_seal_ks >= 0.0) j["skin"]["face"]["lip_seal_ks"] = lip_seal_ks;  // else chew.json's
  j["output"] = json::object();
  merge_face_keys(j["skin"]["face"], face_keys);
  if (const char* extra = std::getenv("JAWSIM_OPEN_MOUTH_FACE_KEYS")) {  // experiments
    merge_face_keys(j["skin"]["face"], json::parse(extra));
  }
  lip_seal_ks = j["skin"]["face"]["lip_seal_ks"].get<double>();
  const Scene scene = parse_scene(j.dump(), chew);
  struct Chew final : FrameSink {
    const Scene* scene = nullptr;
    Iso3 X_WM = Iso3::Identity();
    ChewRun run;
    void on_bodies(int, const AllBodyKinematics& b) override {
      X_WM = b[static_cast<int>(BodyId::kMandible)].X_WB;
    }
    void on_frame(int, const SkinState& s) override {
      for (const auto& [u, l] : scene->face->lip_pairs)
        run.gap_m = std::max(run.gap_m, (s.x(u) - s.x(l)).norm());
      const JawGeometry& g = *scene->jaw->geometry;
      Obstacles bone_and_teeth;
      bone_and_teeth.add(g.upper_teeth, Iso3::Identity());
      bone_and_teeth.add(g.skull, Iso3::Identity());
      bone_and_teeth.add(g.lower_teeth, X_WM);
      bone_and_teeth.add(g.mandible, X_WM);
      run.through_bone_or_teeth =
          std::max(run.through_bone_or_teeth,
                   skin_triangles_through(s, scene->face->triangles, bone_and_teeth));
    }
    void on_jaw(int, const JawFrame& f) override {
      run.opening_rad = std::max(run.opening_rad, f.q.rot_x_rad);
    }
  } sink;
  sink.scene = &scene;
  EXPECT_FALSE(scene.face->lip_pairs.empty());
  const SimulationResult r = simulate(scene, &sink);
  EXPECT_TRUE(r.outcome.ok()) << r.outcome.reason << " at " << r.outcome.t_s;
  std::printf(
      "chew.json, lip seal %.0f N/m: opening up to %.1f deg, largest lip gap %.2f mm, at most "
      "%d skin triangles through bone or teeth\n",
      lip_seal_ks, sink.run.opening_rad * 180 / M_PI, sink.run.gap_m * 1e3,
      sink.run.through_bone_or_teeth);
  return sink.run;
}

// Issue 15: the lips still meet while chewing (gap under 1 mm) with the harmonic field,
// and no skin triangle cuts a tooth or bone in any frame. Measured on chew.json's own
// seal (300 N/m): 11.1 deg of opening, largest lip gap 0.52 mm, 0 triangles through.
// With the former 150 N/m: 0.80 mm on the head before its cheeks were filled (session
// 13), 1.75 mm after (the fuller cheek beside the corners lets the lower lip part).
TEST(FaceOpenMouth, InChewJsonTheLipsMeet) {
  const ChewRun chew = run_chew(-1.0);
  EXPECT_GT(chew.opening_rad, 8.0 * M_PI / 180.0);
  EXPECT_LT(chew.gap_m, 1e-3);
  EXPECT_EQ(chew.through_bone_or_teeth, 0);
}

// With a seal too weak to hold them (1 N/m) the same lip pairs part: the check can fail
// (measured over the first second: 4.0 mm). Only the first second: later the unsealed
// lips press into each other and BDF2's Newton iteration stops converging (1.08 s).
TEST(FaceOpenMouth, WithAWeakLipSealTheLipsPart) {
  const ChewRun chew = run_chew(1.0, 1.0);
  EXPECT_GT(chew.opening_rad, 8.0 * M_PI / 180.0);
  EXPECT_GT(chew.gap_m, 1e-3);
}

// Without the corner region (corner_radius_m 0, the model before issue 15) the first
// edges of the slit tear open as a wedge.
TEST(FaceOpenMouth, WithoutTheCornerRegionTheCornersTear) {
  const OpenMouth o = open_mouth(BlendPath::kArc, 0.0, "", former_band_keys());
  EXPECT_GT(o.max_strain, 2.0);  // measured 2.30, the figure
}

}  // namespace
}  // namespace jawsim
