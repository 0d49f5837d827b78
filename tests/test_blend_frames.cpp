// Blend frames between skull and mandible (blend_frames.hpp): the levels and their
// bodies, the poses against the definition (end frames, constant distance from the
// hinge, the fraction of the angle and of the glide), velocities against finite
// differences of the poses for a moving mandible and a moving skull, and the frozen
// motion; then the face skin's anchors split between neighbouring frames and the
// blend_path key.

#include "jawsim/base/errors.hpp"
#include "jawsim/face/face_skin.hpp"
#include "jawsim/lattice/blend_frames.hpp"
#include "jawsim/scene/scene.hpp"

#include "former_eat_integrator.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>

namespace jawsim {
namespace {

using nlohmann::json;

TEST(BlendFrames, LevelsMapToSkullFramesAndMandible) {
  EXPECT_EQ(blend_body(0), BodyId::kSkull);
  EXPECT_EQ(blend_body(kBlendSteps), BodyId::kMandible);
  EXPECT_EQ(blend_level(BodyId::kSkull), 0);
  EXPECT_EQ(blend_level(BodyId::kMandible), kBlendSteps);
  EXPECT_FALSE(blend_level(BodyId::kWorld).has_value());
  for (int k = 1; k < kBlendSteps; ++k) {
    const int id = static_cast<int>(blend_body(k));
    EXPECT_GE(id, 3);
    EXPECT_LT(id, kBodyCount);
    EXPECT_EQ(blend_level(blend_body(k)), k);
    EXPECT_EQ(std::string(body_name(blend_body(k))), "blend_" + std::to_string(k) + "_of_8");
    // Scene files cannot name them.
    EXPECT_FALSE(body_from_name(body_name(blend_body(k))).has_value());
  }
  // The lift frame, below the skull: a body of its own, level -1.
  const BodyId lift = blend_body(kLowestBlendLevel);
  EXPECT_GE(static_cast<int>(lift), 3);
  EXPECT_LT(static_cast<int>(lift), kBodyCount);
  EXPECT_EQ(blend_level(lift), kLowestBlendLevel);
  EXPECT_EQ(std::string(body_name(lift)), "blend_minus_1_of_8");
  EXPECT_FALSE(body_from_name(body_name(lift)).has_value());
  EXPECT_FALSE(translate_level(lift) > 0 || neck_level(lift) > 0);
}

// The mandible turned about the hinge (X through the pivot) plus a glide.
SinusoidalMotionSpec opening(const Vec3& pivot, const Vec3& glide) {
  SinusoidalMotionSpec s;
  s.body = BodyId::kMandible;
  s.pivot_W = pivot;
  s.axis_W = Vec3(1.0, 0.1, -0.05).normalized();
  s.amplitude_rad = 0.6;
  s.translation_W = glide;
  s.frequency_hz = 0.7;
  s.phase_rad = 0.3;
  return s;
}

TEST(BlendFrames, PosesTurnTheFractionOfTheAngleAboutThePivot) {
  const Vec3 pivot(0.0, 0.01, -0.02);
  const SinusoidalMotion motion(opening(pivot, Vec3::Zero()));
  AllBodyKinematics b;
  motion.kinematics(0.4, b);
  const Iso3& X_WM = b[static_cast<int>(BodyId::kMandible)].X_WB;
  const Eigen::AngleAxisd full(X_WM.linear());
  ASSERT_GT(full.angle(), 0.2);
  const Vec3 p(0.03, -0.05, 0.08);  // a point in the cheek, 10 cm from the hinge
  const double r0 = (p - pivot).cross(full.axis()).norm();
  for (int k = kLowestBlendLevel; k <= kBlendSteps; ++k) {
    const double w = double(k) / kBlendSteps;
    const Iso3& X_WB = b[static_cast<int>(blend_body(k))].X_WB;
    EXPECT_TRUE(X_WB.isApprox(blend_pose(X_WM, w, pivot), 1e-12)) << k;
    // The lift frame (w < 0) turns by |w| of the angle the other way.
    const Eigen::AngleAxisd part(X_WB.linear());
    EXPECT_NEAR(part.angle(), std::abs(w) * full.angle(), 1e-12) << k;
    if (k != 0) {
      EXPECT_NEAR(part.axis().dot(full.axis()), w > 0 ? 1.0 : -1.0, 1e-12) << k;
    }
    // On the arc: the pivot stays put and every point keeps its distance to the axis
    // (a chord would come r (1 - cos(theta / 2)) closer at w = 1/2).
    EXPECT_LT((X_WB * pivot - pivot).norm(), 1e-15) << k;
    EXPECT_NEAR((X_WB * p - pivot).cross(full.axis()).norm(), r0, 1e-12) << k;
  }
  EXPECT_TRUE(b[static_cast<int>(blend_body(0))].X_WB.isApprox(Iso3::Identity()));
}

TEST(BlendFrames, GlideIsSharedByTheFraction) {
  const Vec3 pivot = Vec3::Zero();
  const Vec3 glide(0.001, -0.004, 0.006);
  const SinusoidalMotion motion(opening(pivot, glide));
  AllBodyKinematics b;
  motion.kinematics(0.3, b);
  const Vec3 d = b[static_cast<int>(BodyId::kMandible)].X_WB * pivot - pivot;
  ASSERT_GT(d.norm(), 1e-3);
  for (int k = kLowestBlendLevel; k < kBlendSteps; ++k) {
    const Vec3 d_k = b[static_cast<int>(blend_body(k))].X_WB * pivot - pivot;
    EXPECT_LT((d_k - double(k) / kBlendSteps * d).norm(), 1e-15) << k;
  }
}

// The translating frames (submental_frames "translate"): the skull's rotation, and the
// fraction k / 8 of the chin point's displacement, so the chin point of level 8 is
// where the mandible carries it and every point of level k moves by k / 8 of it.
TEST(BlendFrames, TranslatingFramesTakeTheFractionOfTheChinsDisplacement) {
  const Vec3 chin(0.0, -0.08, 0.076);
  SinusoidalMotion motion(opening(Vec3::Zero(), Vec3(0.001, -0.004, 0.006)));
  motion.set_translate_point_S(chin);
  AllBodyKinematics b;
  motion.kinematics(0.4, b);
  const Iso3& X_WM = b[static_cast<int>(BodyId::kMandible)].X_WB;
  const Vec3 d = X_WM * chin - chin;
  ASSERT_GT(d.norm(), 0.02);
  const Vec3 p(0.02, -0.1, 0.03);  // under the chin
  for (int k = 1; k <= kBlendSteps; ++k) {
    const BodyId id = translate_body(k);
    EXPECT_EQ(translate_level(id), k);
    EXPECT_FALSE(blend_level(id).has_value());
    EXPECT_LT(static_cast<int>(id), kBodyCount);
    EXPECT_EQ(std::string(body_name(id)), "translate_" + std::to_string(k) + "_of_8");
    const Iso3& X_WB = b[static_cast<int>(id)].X_WB;
    EXPECT_TRUE(X_WB.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15)) << k;
    EXPECT_LT((X_WB * p - p - double(k) / kBlendSteps * d).norm(), 1e-15) << k;
    EXPECT_TRUE(X_WB.isApprox(translate_pose(X_WM, double(k) / kBlendSteps, chin), 1e-15)) << k;
  }
  EXPECT_LT((b[static_cast<int>(translate_body(kBlendSteps))].X_WB * chin - X_WM * chin).norm(),
            1e-15);
  EXPECT_EQ(translate_level(BodyId::kMandible), -1);
  EXPECT_EQ(translate_level(blend_body(3)), -1);
}

// The neck frames (neck_scale): the same fraction k / 8 of the chin's displacement with
// each skull-frame component scaled, here (1, 3, 0): three times its descent and none
// of its backward travel; with the default scale they coincide with the translating
// frames.
TEST(BlendFrames, NeckFramesTakeTheScaledFractionOfTheChinsDisplacement) {
  const Vec3 chin(0.0, -0.08, 0.076), s(1.0, 3.0, 0.0);
  SinusoidalMotion motion(opening(Vec3::Zero(), Vec3(0.001, -0.004, 0.006)));
  motion.set_translate_point_S(chin);
  AllBodyKinematics same;
  motion.kinematics(0.4, same);
  motion.set_neck_scale_S(s);
  AllBodyKinematics b;
  motion.kinematics(0.4, b);
  const Iso3& X_WM = b[static_cast<int>(BodyId::kMandible)].X_WB;
  const Vec3 d = X_WM * chin - chin;
  ASSERT_GT(std::abs(d.z()), 0.01);
  const Vec3 p(0.02, -0.11, 0.03);  // the neck's front
  for (int k = 1; k <= kBlendSteps; ++k) {
    const BodyId id = neck_body(k);
    EXPECT_EQ(neck_level(id), k);
    EXPECT_EQ(translate_level(id), -1);
    EXPECT_FALSE(blend_level(id).has_value());
    EXPECT_LT(static_cast<int>(id), kBodyCount);
    EXPECT_EQ(std::string(body_name(id)), "neck_" + std::to_string(k) + "_of_8");
    const Iso3& X_WB = b[static_cast<int>(id)].X_WB;
    const double w = double(k) / kBlendSteps;
    EXPECT_TRUE(X_WB.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15)) << k;
    EXPECT_LT((X_WB * p - p - w * s.cwiseProduct(d)).norm(), 1e-15) << k;
    EXPECT_EQ((X_WB * p - p).z(), 0.0) << k;  // no backward swing
    EXPECT_TRUE(X_WB.isApprox(translate_pose(X_WM, w, chin, s), 1e-15)) << k;
    // The translating frames do not see the scale; with the default the two coincide.
    EXPECT_TRUE(b[static_cast<int>(translate_body(k))].X_WB.isApprox(
        same[static_cast<int>(translate_body(k))].X_WB, 1e-15));
    EXPECT_TRUE(same[static_cast<int>(id)].X_WB.isApprox(
        same[static_cast<int>(translate_body(k))].X_WB, 1e-15));
  }
  EXPECT_EQ(neck_level(translate_body(kBlendSteps)), -1);
  EXPECT_EQ(neck_level(BodyId::kMandible), -1);
}

// Velocities: central differences of the point positions over +-h, to O(h^2).
void expect_velocities_match_poses(const BodyMotion& motion, double t) {
  const double h = 1e-6;
  AllBodyKinematics b, bp, bm;
  motion.kinematics(t, b);
  motion.kinematics(t + h, bp);
  motion.kinematics(t - h, bm);
  const Vec3 q(0.04, -0.03, 0.07);
  for (int id = 0; id < kBodyCount; ++id) {
    const Vec3 fd = (bp[id].point_position(q) - bm[id].point_position(q)) / (2 * h);
    EXPECT_LT((b[id].point_velocity(q) - fd).norm(), 1e-8) << body_name(BodyId(id));
    // The angular velocity: R' R^T = hat(w).
    const Eigen::Matrix3d Rdot = (bp[id].X_WB.linear() - bm[id].X_WB.linear()) / (2 * h);
    const Eigen::Matrix3d W = Rdot * b[id].X_WB.linear().transpose();
    const Vec3 w_fd(W(2, 1), W(0, 2), W(1, 0));
    EXPECT_LT((b[id].w_WB - w_fd).norm(), 1e-7) << body_name(BodyId(id));
  }
}

TEST(BlendFrames, VelocitiesAreTheDerivativesOfThePoses) {
  SinusoidalMotion jaw(opening(Vec3(0.0, 0.01, -0.02), Vec3(0.001, -0.004, 0.006)));
  jaw.set_translate_point_S(Vec3(0.0, -0.08, 0.076));  // the translating frames move too
  jaw.set_neck_scale_S(Vec3(0.5, 3.0, 0.0));           // and the neck frames, scaled
  for (double t : {0.0, 0.2, 0.45, 0.9}) expect_velocities_match_poses(jaw, t);
  // A moving skull: the frames follow the relative motion, carried by the skull.
  SinusoidalMotionSpec head = opening(Vec3(0.01, 0.0, 0.0), Vec3(0.002, 0.0, -0.003));
  head.body = BodyId::kSkull;
  const SinusoidalMotion nod(head);
  for (double t : {0.1, 0.6}) expect_velocities_match_poses(nod, t);
}

// Skull and mandible both turning about axes that change direction (so the relative
// rotation vector turns too and the SO(3) Jacobians matter) and translating, with
// analytic velocities: R_M = Rz(a t) Rx(b t), spatial w_M = a z + Rz(a t) b x;
// R_S = Ry(c t) Rz(c t), w_S = c y + Ry(c t) c z.
class TumblingBodies final : public BodyMotion {
 public:
  Vec3 blend_pivot_S() const override { return Vec3(0.0, 0.005, -0.01); }

 protected:
  void rigid_kinematics(double t, AllBodyKinematics& out) const override {
    const double a = 0.9, b = 1.7, c = 0.4;
    out.fill(BodyKinematics{});
    BodyKinematics& M = out[static_cast<int>(BodyId::kMandible)];
    const Eigen::Matrix3d Rz = Eigen::AngleAxisd(a * t, Vec3::UnitZ()).toRotationMatrix();
    M.X_WB.linear() = Rz * Eigen::AngleAxisd(b * t, Vec3::UnitX()).toRotationMatrix();
    M.X_WB.translation() = Vec3(0.01 * t, -0.02 * t * t, 0.005 * std::sin(t));
    M.w_WB = a * Vec3::UnitZ() + Rz * (b * Vec3::UnitX());
    M.v_WBo = Vec3(0.01, -0.04 * t, 0.005 * std::cos(t));
    BodyKinematics& S = out[static_cast<int>(BodyId::kSkull)];
    const Eigen::Matrix3d Ry = Eigen::AngleAxisd(c * t, Vec3::UnitY()).toRotationMatrix();
    S.X_WB.linear() = Ry * Eigen::AngleAxisd(c * t, Vec3::UnitZ()).toRotationMatrix();
    S.X_WB.translation() = Vec3(0.0, 0.003 * t, 0.0);
    S.w_WB = c * Vec3::UnitY() + Ry * (c * Vec3::UnitZ());
    S.v_WBo = Vec3(0.0, 0.003, 0.0);
  }
};

TEST(BlendFrames, VelocitiesFollowAMotionWhoseAxisTurns) {
  const TumblingBodies bodies;
  for (double t : {0.0, 0.15, 0.4, 0.8}) expect_velocities_match_poses(bodies, t);
}

TEST(BlendFrames, FrozenMotionHoldsTheFramesAtRest) {
  const SinusoidalMotion jaw(opening(Vec3(0.0, 0.01, -0.02), Vec3(0.001, -0.004, 0.006)));
  AllBodyKinematics moving, frozen;
  jaw.kinematics(0.3, moving);
  FrozenMotion(jaw, 0.3).kinematics(5.0, frozen);
  for (int id = 0; id < kBodyCount; ++id) {
    EXPECT_TRUE(frozen[id].X_WB.isApprox(moving[id].X_WB, 1e-14)) << id;
    EXPECT_EQ(frozen[id].w_WB, Vec3::Zero());
    EXPECT_EQ(frozen[id].v_WBo, Vec3::Zero());
  }
}

// A 5 x 5 flat face, lower two rows on the mandible, one parting line between.
SurfaceMesh strip() {
  SurfaceMesh m;
  const int n = 5;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.vertices_W.emplace_back(0.01 * i, -0.01 * j, 0.09);
      m.region.push_back(j >= 3 ? FaceRegion::kLower : FaceRegion::kUpper);
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const int a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.triangles.push_back({a, c, b});
      m.triangles.push_back({b, c, d});
    }
  return m;
}

// submental_frames "translate": below translate_top_m a node's anchors move onto the
// translating frames, the share a smoothstep of the rest height reaching 1 at
// translate_bottom_m, and the frames' mean level is still w K.
TEST(BlendFrames, SubmentalAnchorsMoveOntoTheTranslatingFramesWithDepth) {
  FaceSkinParams p;
  p.blend_width_m = 0.02;
  p.submental_frames = SubmentalFrames::kTranslate;
  p.translate_top_m = -0.005;
  p.translate_bottom_m = -0.035;
  const FaceSkin skin = build_face_skin(strip(), p);
  ASSERT_EQ(skin.translate_share.size(), skin.inner_W.size());
  std::map<std::pair<int, int>, std::array<double, 3>> sums;  // ks, ks level, ks translating
  for (const Anchor& a : skin.model.anchors) {
    int v = -1;
    for (int u = 0; u < static_cast<int>(skin.inner_W.size()); ++u)
      if ((skin.inner_W[u] - a.p_BQ).norm() < 1e-12) v = u;
    ASSERT_GE(v, 0);
    const int t = translate_level(a.body);
    auto& s = sums[{a.node, v}];
    s[0] += a.ks;
    s[1] += a.ks * (t > 0 ? t : blend_level(a.body).value());
    s[2] += t > 0 ? a.ks : 0.0;
  }
  int translating = 0;
  for (const auto& [key, s] : sums) {
    const int v = key.second;
    const double y = skin.inner_W[v].y();  // the vertex's height: the strip's normal is along z
    const double u =
        std::clamp((p.translate_top_m - y) / (p.translate_top_m - p.translate_bottom_m), 0.0, 1.0);
    EXPECT_NEAR(skin.translate_share[v], u * u * (3.0 - 2.0 * u), 1e-12);
    EXPECT_NEAR(s[0], p.anchor_ks, 1e-12);
    EXPECT_NEAR(s[1] / s[0], skin.mandible_weight[v] * kBlendSteps, 1e-9);
    // From level 1 up none of the translating share is on the skull.
    if (skin.mandible_weight[v] >= 1.0 / kBlendSteps) {
      EXPECT_NEAR(s[2], skin.translate_share[v] * p.anchor_ks, 1e-12);
      translating += s[2] > 0.0;
    }
  }
  EXPECT_GT(translating, 0);
  // Off (the default) no anchor is on a translating frame.
  const FaceSkin turn = build_face_skin(strip(), FaceSkinParams{});
  for (const Anchor& a : turn.model.anchors) EXPECT_EQ(translate_level(a.body), -1);
  for (const Anchor& a : skin.model.anchors) EXPECT_EQ(neck_level(a.body), -1);  // neck off
}

// neck_scale: below neck_top_m the translating share of an inner point's anchors moves
// onto the neck frames by a smoothstep sigma that reaches 1 at neck_bottom_m; the
// stiffness and the mean level stay as they were, and on every frame family the split
// is that of the same weight.
TEST(BlendFrames, BelowTheNeckTopTheTranslatingShareMovesOntoTheNeckFrames) {
  FaceSkinParams p;
  p.blend_width_m = 0.02;
  p.submental_frames = SubmentalFrames::kTranslate;
  p.translate_top_m = 0.0;
  p.translate_bottom_m = -0.01;
  p.neck_top_m = -0.015;
  p.neck_bottom_m = -0.035;
  p.neck_scale = Vec3(1.0, 3.0, 0.0);
  const FaceSkin skin = build_face_skin(strip(), p);
  ASSERT_EQ(skin.neck_share.size(), skin.inner_W.size());
  std::map<std::pair<int, int>, std::array<double, 4>> sums;  // ks, ks level, translating, neck
  for (const Anchor& a : skin.model.anchors) {
    int v = -1;
    for (int u = 0; u < static_cast<int>(skin.inner_W.size()); ++u)
      if ((skin.inner_W[u] - a.p_BQ).norm() < 1e-12) v = u;
    ASSERT_GE(v, 0);
    const int t = translate_level(a.body), n = neck_level(a.body);
    auto& s = sums[{a.node, v}];
    s[0] += a.ks;
    s[1] += a.ks * (t > 0 ? t : n > 0 ? n : blend_level(a.body).value());
    s[2] += t > 0 ? a.ks : 0.0;
    s[3] += n > 0 ? a.ks : 0.0;
  }
  int on_neck = 0;
  for (const auto& [key, s] : sums) {
    const int v = key.second;
    const double y = skin.inner_W[v].y();
    const double u = std::clamp((p.neck_top_m - y) / (p.neck_top_m - p.neck_bottom_m), 0.0, 1.0);
    const double sigma = u * u * (3.0 - 2.0 * u);
    EXPECT_NEAR(skin.neck_share[v], sigma, 1e-12);
    EXPECT_NEAR(s[0], p.anchor_ks, 1e-12);
    EXPECT_NEAR(s[1] / s[0], skin.mandible_weight[v] * kBlendSteps, 1e-9);
    if (skin.mandible_weight[v] >= 1.0 / kBlendSteps) {
      const double tau = skin.translate_share[v];
      EXPECT_NEAR(s[2], tau * (1.0 - sigma) * p.anchor_ks, 1e-12);
      EXPECT_NEAR(s[3], tau * sigma * p.anchor_ks, 1e-12);
      on_neck += s[3] > 0.0;
    }
  }
  EXPECT_GT(on_neck, 0);
}

TEST(BlendFrames, FaceAnchorsSplitBetweenNeighbouringFrames) {
  FaceSkinParams p;
  p.blend_width_m = 0.02;
  const FaceSkin arc = build_face_skin(strip(), p);
  p.blend_path = BlendPath::kChord;
  const FaceSkin chord = build_face_skin(strip(), p);
  // Per (node, inner point): the stiffness adds up to anchor_ks and the frames' mean
  // level is w K, on neighbouring levels (arc) or on the two end bodies (chord).
  for (const FaceSkin* skin : {&arc, &chord}) {
    // Which inner point an anchor holds: the vertex whose inner point it is.
    auto inner_vertex = [skin](const Vec3& p_BQ) {
      for (int v = 0; v < static_cast<int>(skin->inner_W.size()); ++v)
        if ((skin->inner_W[v] - p_BQ).norm() < 1e-12) return v;
      return -1;
    };
    std::map<std::pair<int, int>, std::vector<const Anchor*>> pairs;  // (node, inner vertex)
    for (const Anchor& a : skin->model.anchors) {
      const int v = inner_vertex(a.p_BQ);
      ASSERT_GE(v, 0);
      pairs[{a.node, v}].push_back(&a);
    }
    for (const auto& [key, list] : pairs) {
      double ks = 0.0, level = 0.0;
      int lo = kBlendSteps, hi = 0;
      for (const Anchor* a : list) {
        ks += a->ks;
        const int k = blend_level(a->body).value();
        level += a->ks * k;
        lo = std::min(lo, k);
        hi = std::max(hi, k);
      }
      EXPECT_NEAR(ks, p.anchor_ks, 1e-12);
      EXPECT_NEAR(level / ks, skin->mandible_weight[key.second] * kBlendSteps, 1e-9);
      if (skin == &arc) {
        EXPECT_LE(hi - lo, 1);
      } else {
        EXPECT_TRUE(lo == 0 || lo == kBlendSteps);
        EXPECT_TRUE(hi == 0 || hi == kBlendSteps);
      }
    }
  }
  // The band does use intermediate frames on the arc path.
  int intermediate = 0;
  for (const Anchor& a : arc.model.anchors) {
    const int k = blend_level(a.body).value();
    intermediate += k > 0 && k < kBlendSteps;
  }
  EXPECT_GT(intermediate, 0);
  EXPECT_EQ(arc.blend_path, BlendPath::kArc);
  EXPECT_EQ(chord.blend_path, BlendPath::kChord);
}

const std::string kEat = std::string(JAWSIM_SOURCE_ASSETS) + "/scenes/eat.json";

json eat_on_the_coarse_face() {
  std::ifstream in(kEat);
  json j = json::parse(in);
  j["skin"]["face"] = testing::former_eat_face();  // the face's keys, not the head's
  j["skin"]["face"]["mesh"] = "../meshes/face_coarse.glb";
  return j;
}

TEST(BlendFrames, BlendPathKeyIsReadAndChecked) {
  json j = eat_on_the_coarse_face();
  EXPECT_EQ(parse_scene(j.dump(), kEat).face->blend_path, BlendPath::kArc);
  j["skin"]["face"]["blend_path"] = "chord";
  EXPECT_EQ(parse_scene(j.dump(), kEat).face->blend_path, BlendPath::kChord);
  j["skin"]["face"]["blend_path"] = "spiral";
  try {
    parse_scene(j.dump(), kEat);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              kEat + ": skin.face.blend_path: unknown blend path 'spiral' (expected arc or chord)");
  }
  j["skin"]["face"]["blend_path"] = 3;
  try {
    parse_scene(j.dump(), kEat);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), kEat);
    EXPECT_EQ(e.key_path(), "skin.face.blend_path");
    std::printf("%s\n", e.what());
  }
}

}  // namespace
}  // namespace jawsim
