// Skin-bone contact (bone_contact.hpp, convex_pieces.hpp): the depth of a half-space
// piece against the exact distance, force and Jacobian against finite differences of
// the energy and of the force, a node resting on bone at the analytic depth m g / k_c
// under both implicit methods, the bundled mandible's pieces against its mesh, the head
// at rest untouched, and the scene key's messages.

#include "jawsim/base/errors.hpp"
#include "jawsim/lattice/bone_contact.hpp"
#include "jawsim/lattice/convex_pieces.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/lattice/integrator.hpp"
#include "jawsim/lattice/newton_matrix.hpp"
#include "jawsim/scene/scene.hpp"

#include "former_eat_integrator.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace jawsim {
namespace {

using nlohmann::json;

const std::string kAssets = JAWSIM_SOURCE_ASSETS;

// The box [lo, hi] as a piece: the six axis planes.
ConvexPiece box_piece(const Vec3& lo, const Vec3& hi, BodyId body) {
  ConvexPiece c;
  c.body = body;
  for (int a = 0; a < 3; ++a) {
    c.n_B.push_back(Vec3::Unit(a));
    c.d_m.push_back(hi[a]);
    c.n_B.push_back(-Vec3::Unit(a));
    c.d_m.push_back(-lo[a]);
  }
  c.box_min_B = lo;
  c.box_max_B = hi;
  return c;
}

// The bone box both force tests press nodes into, in the mandible's frame.
ConvexPiece moved_box() {
  return box_piece(Vec3(-0.01, -0.01, -0.01), Vec3(0.02, 0.01, 0.03), BodyId::kMandible);
}

// Points given in B, in W (3n).
Eigen::VectorXd world_positions(const Iso3& X_WB, const std::vector<Vec3>& p_B) {
  Eigen::VectorXd x(3 * p_B.size());
  for (std::size_t i = 0; i < p_B.size(); ++i) x.segment<3>(3 * i) = X_WB * p_B[i];
  return x;
}

// -dE/dx and -df/dx at node i of x0 (3 nodes) by central differences of step h.
struct NodeDifferences {
  Vec3 minus_grad_E = Vec3::Zero();
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
};

NodeDifferences node_differences(const BoneContact& contact, const AllBodyKinematics& bodies,
                                 const Eigen::VectorXd& x0, int i, double h = 1e-7) {
  NodeDifferences D;
  for (int d = 0; d < 3; ++d) {
    Eigen::VectorXd xp = x0, xm = x0;
    xp[3 * i + d] += h;
    xm[3 * i + d] -= h;
    D.minus_grad_E[d] = -(bone_contact_energy(contact, bodies, xp.data()) -
                          bone_contact_energy(contact, bodies, xm.data())) /
                        (2 * h);
    Eigen::VectorXd fp = Eigen::VectorXd::Zero(x0.size()), fm = Eigen::VectorXd::Zero(x0.size());
    add_bone_contact_force(contact, bodies, i, xp.data(), fp.data());
    add_bone_contact_force(contact, bodies, i, xm.data(), fm.data());
    D.J.col(d) = -(fp - fm).segment<3>(3 * i) / (2 * h);
  }
  return D;
}

// A tilted, moved body: the mandible's frame turned 0.4 rad about (1, 2, 3) and shifted.
AllBodyKinematics moved_mandible() {
  AllBodyKinematics b{};
  BodyKinematics& m = b[static_cast<int>(BodyId::kMandible)];
  m.X_WB = Iso3::Identity();
  m.X_WB.linear() = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  m.X_WB.translation() = Vec3(0.01, -0.02, 0.005);
  return b;
}

TEST(BoneContact, DepthInsideABoxIsTheDistanceToItsNearestFace) {
  const ConvexPiece c = box_piece(Vec3(0, 0, 0), Vec3(0.02, 0.01, 0.04), BodyId::kMandible);
  int plane = -1;
  EXPECT_NEAR(c.depth(Vec3(0.005, 0.007, 0.02), plane), 0.003, 1e-15);  // nearest: y = 0.01
  EXPECT_EQ(plane, 2);
  EXPECT_NEAR(c.depth(Vec3(0.019, 0.005, 0.02), plane), 0.001, 1e-15);  // x = 0.02
  EXPECT_EQ(plane, 0);
  EXPECT_LT(c.depth(Vec3(0.03, 0.005, 0.02), plane), 0.0);  // outside
}

// f = -dE/dx and K = -df/dx by central differences, at nodes inside a piece carried
// by a turned and shifted body (so the frame change is exercised), away from the kinks
// where the nearest face changes.
TEST(BoneContact, ForceAndJacobianMatchFiniteDifferences) {
  const AllBodyKinematics bodies = moved_mandible();
  const ConvexPiece c = moved_box();
  const Iso3& X = bodies[static_cast<int>(BodyId::kMandible)].X_WB;
  const Eigen::VectorXd x0 = world_positions(
      X, {Vec3(0.0, 0.007, 0.0), Vec3(0.017, 0.0, 0.01), Vec3(0.005, -0.002, 0.027)});
  // s = 0 (plain penalty) and s = 5 mm (all three depths of 3 mm on the smooth rise) and
  // s = 1 mm (beyond it).
  for (double smooth : {0.0, 0.005, 0.001}) {
    const BoneContact contact = make_bone_contact({c}, Eigen::VectorXd::Constant(9, 1.0), 1500.0,
                                                  10.0, smooth);  // rest far outside: all tested
    ASSERT_EQ(contact.nodes.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      Eigen::VectorXd f = Eigen::VectorXd::Zero(9);
      add_bone_contact_force(contact, bodies, i, x0.data(), f.data());
      ASSERT_GT(f.segment<3>(3 * i).norm(), 0.5) << "node " << i << " is pushed";
      Eigen::Matrix3d K;
      ASSERT_TRUE(bone_contact_stiffness(contact, bodies, i, x0.data(), K));
      EXPECT_LT((K - K.transpose()).norm(), 1e-12);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(K).eigenvalues().minCoeff(),
                -1e-9);  // positive semi-definite
      const NodeDifferences D = node_differences(contact, bodies, x0, i);
      for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(f[3 * i + d], D.minus_grad_E[d], 1e-6 * f.segment<3>(3 * i).norm())
            << i << "," << d;
        EXPECT_LT((D.J.col(d) - K.col(d)).norm(), 1e-6 * K.norm()) << i << "," << d;
      }
    }
  }
}

// The soft maximum's bounds (header): delta - r log K <= delta_r <= delta everywhere
// inside, delta_r = delta to rounding deep in a face region (the other planes' weights
// below exp(-40)), r log 2 below it on an edge's bisector and r log 3 at a corner's, and
// delta_r -> delta as r -> 0.
TEST(BoneContact, RoundedDepthLiesWithinRLogKBelowTheExactDepth) {
  const ConvexPiece c = box_piece(Vec3(0, 0, 0), Vec3(0.02, 0.02, 0.04), BodyId::kMandible);
  const double r = 0.001;
  Vec3 m;
  Eigen::Matrix3d H;
  int plane = -1;
  for (int i = 0; i < 200; ++i) {
    const Vec3 p = Vec3(0.01, 0.01, 0.02) + 0.0099 * Vec3::Random().cwiseProduct(Vec3(1, 1, 2));
    const double delta = c.depth(p, plane), delta_r = c.rounded_depth(p, r, m, &H);
    EXPECT_LE(delta_r, delta) << p.transpose();
    EXPECT_GE(delta_r, delta - r * std::log(6.0)) << p.transpose();
    EXPECT_LE(m.norm(), 1.0 + 1e-12);
  }
  // With r = 0.1 mm, planes 4 mm or more beyond the nearest weigh under exp(-40) and
  // are left out: deep in the face region of y = 0.02 the depth is exact, on the edge
  // x = y = 0.02 (2 mm from both, 18 from the rest) it is r log 2 less, at the corner
  // with z = 0.04 r log 3.
  const double r0 = 1e-4;
  EXPECT_NEAR(c.rounded_depth(Vec3(0.01, 0.0195, 0.02), r0, m, &H), 0.0005, 1e-15);
  EXPECT_EQ(m, Vec3::UnitY());
  EXPECT_NEAR(c.rounded_depth(Vec3(0.018, 0.018, 0.02), r0, m, &H), 0.002 - r0 * std::log(2.0),
              1e-15);
  EXPECT_NEAR((m - Vec3(0.5, 0.5, 0)).norm(), 0.0, 1e-15);  // the mean of the two normals
  EXPECT_NEAR(c.rounded_depth(Vec3(0.018, 0.018, 0.038), r0, m, &H), 0.002 - r0 * std::log(3.0),
              1e-15);
  const Vec3 p(0.017, 0.0185, 0.02);  // 3 and 1.5 mm below two faces
  double previous_gap = 1.0;
  for (double rr : {1e-3, 3e-4, 1e-4}) {
    const double gap = c.depth(p, plane) - c.rounded_depth(p, rr, m, &H);
    EXPECT_GT(gap, 0.0);
    EXPECT_LT(gap, 0.5 * previous_gap);
    previous_gap = gap;
  }
  EXPECT_EQ(c.rounded_depth(p, 0.0, m, &H), c.depth(p, plane));
  EXPECT_EQ(m, Vec3::UnitY());
}

// With rounding the force is the energy's gradient and the stiffness block is the
// positive part of the force's Jacobian (its negative eigenvalues, from sliding round an
// edge, set to 0), both against central differences at nodes near an edge and a corner
// of a piece on a turned body. And the force's direction turns continuously along a
// path across the edge, where the exact nearest plane flips it by 90 degrees.
TEST(BoneContact, RoundedContactForceIsTheEnergyGradientAndTurnsContinuously) {
  const AllBodyKinematics bodies = moved_mandible();
  const ConvexPiece c = moved_box();
  const Iso3& X = bodies[static_cast<int>(BodyId::kMandible)].X_WB;
  const Eigen::VectorXd x0 = world_positions(
      X, {Vec3(0.0185, 0.0082, 0.01), Vec3(0.0175, 0.0075, 0.0275), Vec3(0.005, 0.007, 0.01)});
  const BoneContact contact =
      make_bone_contact({c}, Eigen::VectorXd::Constant(9, 1.0), 1500.0, 10.0, 0.0005, 0.001);
  ASSERT_EQ(contact.nodes.size(), 3u);
  int clamped = 0;
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd f = Eigen::VectorXd::Zero(9);
    add_bone_contact_force(contact, bodies, i, x0.data(), f.data());
    ASSERT_GT(f.segment<3>(3 * i).norm(), 0.1) << "node " << i << " is pushed";
    Eigen::Matrix3d K;
    ASSERT_TRUE(bone_contact_stiffness(contact, bodies, i, x0.data(), K));
    const NodeDifferences D = node_differences(contact, bodies, x0, i);
    const Eigen::Matrix3d& J = D.J;
    EXPECT_LT((f.segment<3>(3 * i) - D.minus_grad_E).norm(), 1e-6 * f.segment<3>(3 * i).norm())
        << "node " << i;
    EXPECT_LT((J - J.transpose()).norm(), 1e-5 * J.norm()) << "a Hessian is symmetric";
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (J + J.transpose()));
    if (eig.eigenvalues().minCoeff() < 0.0) ++clamped;
    const Eigen::Matrix3d J_plus = eig.eigenvectors() *
                                   eig.eigenvalues().cwiseMax(0.0).asDiagonal() *
                                   eig.eigenvectors().transpose();
    EXPECT_LT((K - J_plus).norm(), 1e-5 * J.norm()) << "node " << i << "\n" << K << "\n" << J;
  }
  EXPECT_GE(clamped, 1) << "the edge's and corner's nodes exercise the projection";
  // Along the bisector's normal through the edge x = 0.02, y = 0.01 (1.5 mm deep), in
  // 0.02 mm steps: the force's direction turns by at most 3 degrees a step when rounded,
  // and by 90 degrees in one step when not.
  const BoneContact sharp =
      make_bone_contact({c}, Eigen::VectorXd::Constant(3, 1.0), 1500.0, 10.0, 0.0005, 0.0);
  const BoneContact one =
      make_bone_contact({c}, Eigen::VectorXd::Constant(3, 1.0), 1500.0, 10.0, 0.0005, 0.001);
  auto largest_turn = [&](const BoneContact& k) {
    double turn = 0.0;
    Vec3 before = Vec3::Zero();
    for (int s = -25; s <= 25; ++s) {
      const Vec3 p_B = Vec3(0.02, 0.01, 0.01) - 0.0015 * Vec3(1, 1, 0).normalized() +
                       0.00002 * s * Vec3(1, -1, 0).normalized();
      const Vec3 x = X * p_B;
      Vec3 f = Vec3::Zero();
      add_bone_contact_force(k, bodies, 0, x.data(), f.data());
      EXPECT_GT(f.norm(), 0.0) << "inside all along";
      if (s > -25)
        turn = std::max(turn, std::acos(std::clamp(before.dot(f.normalized()), -1.0, 1.0)));
      before = f.normalized();
    }
    return turn * 180.0 / M_PI;
  };
  EXPECT_NEAR(largest_turn(sharp), 90.0, 1e-6);
  EXPECT_LT(largest_turn(one), 3.0);
}

// One node of mass m under gravity on the top face of a bone box: it comes to rest where
// the contact carries its weight, delta = m g / k_c below the face (plus s / 2 with the
// smooth onset), under backward Euler and BDF2 (whose Newton matrices now hold
// F'(delta) n n^T).
TEST(BoneContact, ANodeRestingOnBoneSinksByItsWeightOverTheStiffness) {
  const double m = 2e-4, g = 9.81, k = 800.0;  // m g / k = 2.45 um
  for (double smooth : {0.0, 2e-6})
    for (Method method : {Method::kBackwardEuler, Method::kBdf2}) {
      SkinModel model;
      model.mass_kg = {m};
      model.gravity = Vec3(0, -g, 0);
      model.node_damping = 0.05;
      finalize_skin_model(model);
      SkinState s;
      s.x_W = Eigen::Vector3d(0.001, 0.0005, 0.002);  // 0.5 mm above the face y = 0
      s.v_W = Eigen::Vector3d::Zero();
      model.bone_contact = make_bone_contact(
          {box_piece(Vec3(-0.01, -0.02, -0.01), Vec3(0.01, 0.0, 0.01), BodyId::kSkull)}, s.x_W, k,
          0.01, smooth);
      ASSERT_EQ(model.bone_contact.nodes.size(), 1u);
      IntegratorConfig c;
      c.method = method;
      c.dt_s = 1e-3;
      c.newton_tol_m = 1e-11;  // far below the 2.45 um asked for
      Integrator integ(model, c);
      integ.reset(s);
      const StaticBodies still;
      ASSERT_TRUE(integ.advance_to(s, still, 3.0).ok());
      const double delta = m * g / k + smooth / 2;  // m g / k >= s / 2 here
      EXPECT_NEAR(s.x_W.y(), -delta, 1e-3 * delta) << method_name(method) << " s " << smooth;
      EXPECT_NEAR(s.x_W.x(), 0.001, 1e-12);
    }
}

// The k-DOP of the piece of a wedge: every mandible vertex lies in (or on) the union of
// the pieces, and the union hugs the bone: points 3 mm outside the mesh along its
// vertex normals are outside every piece for most vertices (the pieces are convex and
// the bone is not, so vertices in concave spots, the sigmoid notch, the lingual side of
// the arch, the necks under the condyles, have their outside points covered).
TEST(BoneContact, TheMandiblesPiecesCoverItAndHugIt) {
  const json eat = json::parse(std::ifstream(kAssets + "/scenes/eat.json"));
  const Scene scene = parse_scene(eat.dump(), kAssets + "/scenes/eat.json");
  std::vector<Vec3> v;
  std::vector<std::array<int, 3>> t;
  for (const TriangleMesh& m : scene.jaw->geometry->mandible) {
    const int base = static_cast<int>(v.size());
    v.insert(v.end(), m.vertices.begin(), m.vertices.end());
    for (const auto& tri : m.triangles) t.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  }
  const std::vector<ConvexPiece> pieces = wedge_pieces(v, t, BodyId::kMandible, WedgeSlicing{});
  EXPECT_GT(pieces.size(), 32u);  // 16 wedges x 3 bands, less the empty cells
  EXPECT_LE(pieces.size(), 48u);
  std::vector<Vec3> normal(v.size(), Vec3::Zero());
  for (const auto& tri : t) {
    const Vec3 n = (v[tri[1]] - v[tri[0]]).cross(v[tri[2]] - v[tri[0]]);
    for (int c : tri) normal[c] += n;
  }
  int uncovered = 0, outside_far = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    double deepest = -1.0, deepest_out = -1.0;
    int plane = -1;
    const Vec3 out = v[i] + 0.003 * normal[i].normalized();
    for (const ConvexPiece& p : pieces) {
      deepest = std::max(deepest, p.depth(v[i], plane));
      deepest_out = std::max(deepest_out, p.depth(out, plane));
    }
    uncovered += deepest < -1e-12;
    outside_far += deepest_out < 0.0;
  }
  EXPECT_EQ(uncovered, 0);
  EXPECT_GT(outside_far, 0.8 * v.size());  // measured 82 %
}

// eat.json's scene with the face mesh and face keys replaced.
json eat_with(const std::string& mesh, const json& keys) {
  json j = json::parse(std::ifstream(kAssets + "/scenes/eat.json"));
  j["skin"]["face"] = testing::former_eat_face();  // without the head's contact
  j["skin"]["face"]["mesh"] = mesh;
  for (const auto& [key, value] : keys.items()) j["skin"]["face"][key] = value;
  return j;
}

// Off unless asked for; on, the head at rest is untouched: no tested node starts inside
// a piece (pairs that would are left out), so the net force at t = 0 is bit for bit the
// one without contact.
TEST(BoneContact, OffByDefaultAndTheHeadAtRestIsUntouched) {
  const std::string file = kAssets + "/scenes/eat.json";
  const Scene off = parse_scene(eat_with("../meshes/head.glb", json::object()).dump(), file);
  EXPECT_TRUE(off.skin->bone_contact.empty());
  const Scene on = parse_scene(
      eat_with("../meshes/head.glb", {{"bone_contact", {{"ks_N_m", 2000}, {"margin_m", 0.0045}}}})
          .dump(),
      file);
  const BoneContact& c = on.skin->bone_contact;
  EXPECT_EQ(c.pieces.size(), 40u);
  // With a margin of 4.5 mm a few nodes lie inside a piece grown by it at rest, where a
  // piece's hull fills a concave spot of the bone beside the molars and over the ramus
  // (measured 42 pairs; at eat.json's 2.5 mm none since session 14's smoothing of the
  // side of the face, 45 before): they are left out of that piece, so the rest state is
  // the same.
  std::printf("head.glb: %zu of %d nodes tested against %zu pieces, %d pairs left out at rest\n",
              c.nodes.size(), on.skin->node_count(), c.pieces.size(), c.excluded_at_rest);
  EXPECT_GT(c.excluded_at_rest, 0);
  EXPECT_LT(c.excluded_at_rest, 0.02 * c.nodes.size());
  AllBodyKinematics bodies{};
  StaticBodies().kinematics(0.0, bodies);
  EXPECT_EQ(bone_contact_max_depth(c, bodies, on.initial.x_W.data()), 0.0);
  Eigen::VectorXd f_on(on.initial.x_W.size()), f_off(on.initial.x_W.size());
  compute_net_forces(*on.skin, bodies, on.initial.x_W.data(), on.initial.v_W.data(), f_on.data());
  compute_net_forces(*off.skin, bodies, off.initial.x_W.data(), off.initial.v_W.data(),
                     f_off.data());
  EXPECT_TRUE(f_on == f_off);
}

// The pairs left out at rest are a warning only when they are many (over 2 % of the
// tested nodes: pieces too coarse or a margin too wide for the skin). eat.json has none
// (its skin at rest is at least its 2.5 mm margin clear of every piece); a few are not a
// warning either (OffByDefaultAndTheHeadAtRestIsUntouched: 42 at 4.5 mm).
TEST(BoneContact, ManyNodesInsideAPieceAtRestAreAWarning) {
  const std::string file = kAssets + "/scenes/eat.json";
  const Scene eat = load_scene(file);
  EXPECT_FALSE(eat.skin->bone_contact.empty());
  EXPECT_EQ(eat.skin->bone_contact.excluded_at_rest, 0);
  EXPECT_TRUE(eat.warnings.empty()) << eat.warnings.front();
  const Scene few = parse_scene(
      eat_with("../meshes/head.glb", {{"bone_contact", {{"margin_m", 0.0045}}}}).dump(), file);
  EXPECT_GT(few.skin->bone_contact.excluded_at_rest, 0);
  EXPECT_TRUE(few.warnings.empty()) << few.warnings.front();
  const Scene wide = parse_scene(
      eat_with("../meshes/head.glb", {{"bone_contact", {{"margin_m", 0.008}}}}).dump(), file);
  const int left_out = wide.skin->bone_contact.excluded_at_rest;
  ASSERT_GT(left_out, 0.02 * wide.skin->bone_contact.nodes.size());
  ASSERT_EQ(wide.warnings.size(), 1u);
  EXPECT_EQ(wide.warnings.front(), file + ": skin.face.bone_contact: " + std::to_string(left_out) +
                                       " (node, piece) pairs have the node inside the piece at "
                                       "rest and are left out of the contact (lower margin_m or "
                                       "use more pieces)");
}

TEST(BoneContact, BadKeysAreRefusedWithTheirKey) {
  const std::vector<std::pair<json, std::string>> cases = {
      {{{"ks_N_m", -5}}, "s.json: skin.face.bone_contact.ks_N_m: must be > 0, got -5"},
      {{{"ks_N_m", 0}}, "s.json: skin.face.bone_contact.ks_N_m: must be > 0, got 0"},
      {{{"smooth_m", -1e-4}}, "s.json: skin.face.bone_contact.smooth_m: must be >= 0, got -0.0001"},
      {{{"round_m", -1e-4}}, "s.json: skin.face.bone_contact.round_m: must be >= 0, got -0.0001"},
      {{{"margin_m", -0.001}}, "s.json: skin.face.bone_contact.margin_m: must be >= 0, got -0.001"},
      {{{"reach_m", -1}}, "s.json: skin.face.bone_contact.reach_m: must be >= 0, got -1"},
      {{{"pieces", 0}}, "s.json: skin.face.bone_contact.pieces: must be in [1, 256], got 0"},
      {{{"directions", 3}},
       "s.json: skin.face.bone_contact.directions: must be in [6, 4096], got 3"},
      {{{"stiffness", 3}},
       "s.json: skin.face.bone_contact.stiffness: unknown key (expected one of: ks_N_m, "
       "smooth_m, round_m, margin_m, reach_m, pieces, bands, directions)"},
  };
  for (const auto& [keys, message] : cases) {
    try {
      parse_scene(eat_with("../meshes/face_coarse.glb", {{"bone_contact", keys}}).dump(),
                  kAssets + "/scenes/s.json");
      ADD_FAILURE() << "no error for " << keys.dump();
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.substr(what.find("s.json")), message);
    }
  }
  // A scene without a jaw has no mandible to contact.
  json j = eat_with("../meshes/face_coarse.glb", {{"bone_contact", json::object()}});
  j.erase("jaw");
  j["kinematic_motion"] = {{"body", "mandible"}, {"axis", {1, 0, 0}}, {"amplitude_rad", 0.1}};
  try {
    parse_scene(j.dump(), kAssets + "/scenes/s.json");
    ADD_FAILURE() << "no error without a jaw";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.substr(what.find("s.json")),
              "s.json: skin.face.bone_contact: needs a 'jaw' with a mandible mesh: the skin "
              "contacts that bone");
  }
}

}  // namespace
}  // namespace jawsim
