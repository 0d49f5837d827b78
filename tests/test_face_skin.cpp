// The two-layer face built from a surface mesh, on a flat test face with a mouth slit
// (make_slit_sheet): topology counts, masses, blend weights, rest and sag, and what
// happens when the lower inner piece rotates away.

#include "jawsim/face/face_skin.hpp"
#include "jawsim/lattice/blend_frames.hpp"
#include "jawsim/lattice/forces.hpp"
#include "jawsim/run/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <vector>

namespace jawsim {
namespace {

// 21 x 21 vertices over 10 x 10 cm in front of the hinge, mouth slit 4 cm wide.
SurfaceMesh test_face() {
  return make_slit_sheet(21, 21, 0.10, 0.10, -0.04, 0.09, 0.02);
}

int count_interior_edges(const SurfaceMesh& m) {
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k)
      ++uses[{std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])}];
  int interior = 0;
  for (const auto& [e, n] : uses) interior += n == 2 ? 1 : 0;
  return interior;
}

TEST(FaceSkin, TopologyAndMasses) {
  const SurfaceMesh mesh = test_face();
  FaceSkinParams p;
  const FaceSkin skin = build_face_skin(mesh, p);
  EXPECT_EQ(skin.model.node_count(), mesh.vertex_count());
  EXPECT_EQ(mesh.vertex_count(), 21 * 21 + 7);  // the slit's 7 inner vertices twice
  EXPECT_EQ(skin.edge_springs, static_cast<int>(mesh_edges(mesh).size()));
  EXPECT_EQ(skin.flap_springs, count_interior_edges(mesh));
  EXPECT_EQ(skin.model.spring_count(), skin.edge_springs + skin.flap_springs);
  double total = 0.0;
  for (double m : skin.model.mass_kg) total += m;
  EXPECT_NEAR(total, p.density_kg_m3 * p.thickness_m * 0.10 * 0.10, 1e-12);
  // Every outer node is tied to its own inner point at depth t along the inward normal.
  for (int i = 0; i < skin.model.node_count(); ++i) {
    EXPECT_NEAR((skin.initial.x(i) - skin.inner_W[i]).norm(), p.thickness_m, 1e-12);
    EXPECT_LT(skin.inner_W[i].z(), skin.initial.x(i).z());
  }
}

TEST(FaceSkin, BlendWeightsFollowTheSurfaceDistanceToTheParting) {
  const SurfaceMesh mesh = test_face();
  FaceSkinParams p;
  p.blend_width_m = 0.015;
  const FaceSkin skin = build_face_skin(mesh, p);
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    const double w = skin.mandible_weight[i];
    const double d = skin.parting_distance_m[i];
    ASSERT_TRUE(std::isfinite(d));
    if (d >= p.blend_width_m) {
      EXPECT_EQ(w, mesh.region[i] == FaceRegion::kLower ? 1.0 : 0.0);
    } else {
      EXPECT_GT(w, 0.0);
      EXPECT_LT(w, 1.0);
    }
    EXPECT_EQ(w >= 0.5, mesh.region[i] == FaceRegion::kLower) << i;
  }
  // The lips at the slit's centre are far from the parting line along the surface
  // (the slit is cut): they follow their own body although they touch.
  int centre_lips = 0;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    const Vec3& x = mesh.vertices_W[i];
    if (std::abs(x.x()) < 1e-9 && std::abs(x.y() + 0.04) < 1e-9) {
      // Nearest crossing edge: upper lip copy at |x| = 15 mm to the corner at 20 mm.
      EXPECT_GE(skin.parting_distance_m[i], 0.0175 - 1e-9);
      EXPECT_EQ(skin.mandible_weight[i], mesh.region[i] == FaceRegion::kLower ? 1.0 : 0.0);
      ++centre_lips;
    }
  }
  EXPECT_EQ(centre_lips, 2);
  // C1 smoothstep: 0.5 on the line, flat at the band's ends.
  EXPECT_DOUBLE_EQ(mandible_blend(0.0, 0.01), 0.5);
  EXPECT_LT((mandible_blend(0.01, 0.01) - mandible_blend(0.01 - 1e-7, 0.01)) / 1e-7, 1e-2);
}

// The corner region: exactly the two ends of the slit are corners (distance 0, weight
// 1/2); beyond corner_radius_m every weight is the plain band's; inside, the weight is
// drawn toward 1/2 linearly in the corner distance.
TEST(FaceSkin, CornerRegionDrawsWeightsTowardAHalfNearTheMouthCorners) {
  const SurfaceMesh mesh = test_face();
  FaceSkinParams p;
  p.blend_width_m = 0.015;
  const FaceSkin plain = build_face_skin(mesh, p);
  p.corner_radius_m = 0.01;
  const FaceSkin corner = build_face_skin(mesh, p);
  int corners = 0;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    const double d = corner.corner_distance_m[i];
    ASSERT_TRUE(std::isfinite(d));
    const double w0 = plain.mandible_weight[i], w = corner.mandible_weight[i];
    if (d == 0.0) {
      ++corners;
      EXPECT_DOUBLE_EQ(w, 0.5);
    } else if (d >= p.corner_radius_m) {
      EXPECT_EQ(w, w0);
    } else {
      EXPECT_NEAR(w, 0.5 + (w0 - 0.5) * d / p.corner_radius_m, 1e-15);
      EXPECT_LE(std::abs(w - 0.5), std::abs(w0 - 0.5));
    }
  }
  EXPECT_EQ(corners, 2);
  EXPECT_DOUBLE_EQ(corner_blend(0.9, 0.0, 0.0), 0.9);  // R = 0: off
  EXPECT_DOUBLE_EQ(corner_blend(1.0, 0.005, 0.01), 0.75);
}

// blend_field harmonic: w is pinned to 0 on upper-face nodes farther than
// harmonic_upper_m from the parting line, to 1 on lower-face nodes farther than
// harmonic_lower_m, to the corner ramp on the slit's boundary nodes; every other node
// satisfies the discrete Laplace equation sum_j (w_j - w_i) / l_ij = 0 (a clamp to
// [0, 1] would break it: a harmonic function keeps within its boundary values anyway).
// The modiolus: edge springs near a mouth corner are stiffer, by the factor that falls
// linearly from modiolus_edge_scale at the corner to 1 at modiolus_radius_m; the rest,
// and every edge without a modiolus, keep edge_ks and edge_kd.
TEST(FaceSkin, TheModiolusStiffensTheEdgesNearTheCornersOnly) {
  const SurfaceMesh mesh = test_face();
  FaceSkinParams p;
  p.modiolus_radius_m = 0.015;
  p.modiolus_edge_scale = 5.0;
  const FaceSkin skin = build_face_skin(mesh, p);
  const FaceSkin plain = build_face_skin(mesh, FaceSkinParams{});
  ASSERT_EQ(skin.edge_springs, plain.edge_springs);
  int stiffened = 0;
  for (int k = 0; k < skin.edge_springs; ++k) {
    const Spring& sp = skin.model.springs[k];
    const double d = 0.5 * (skin.corner_distance_m[sp.a] + skin.corner_distance_m[sp.b]);
    const double scale =
        d < p.modiolus_radius_m ? 1.0 + 4.0 * (1.0 - d / p.modiolus_radius_m) : 1.0;
    EXPECT_NEAR(sp.ks, scale * p.edge_ks, 1e-9);
    EXPECT_NEAR(sp.kd, scale * p.edge_kd, 1e-12);
    EXPECT_EQ(plain.model.springs[k].ks, p.edge_ks);
    stiffened += scale > 1.0;
  }
  EXPECT_GT(stiffened, 4);                      // both corners' neighbourhoods
  EXPECT_LT(stiffened, skin.edge_springs / 4);  // and nothing else
}

// anchor_area_m2: every anchor of a node whose lumped area A exceeds the reference is
// stiffer by A / A_ref (its sag m g / k then stays that of a node of the reference
// area); smaller nodes keep anchor_ks. Compared anchor by anchor with the plain skin.
TEST(FaceSkin, AnchorsGrowWithTheAreaAboveTheReference) {
  const SurfaceMesh mesh = test_face();
  FaceSkinParams p;
  const FaceSkin plain = build_face_skin(mesh, p);
  // The sheet's interior nodes have 6 triangles of 5 x 5 mm / 2: A = 25 mm^2; border
  // nodes less. A reference of 20 mm^2 stiffens the interior by 1.25 and not the rim.
  p.anchor_area_m2 = 20e-6;
  const FaceSkin scaled = build_face_skin(mesh, p);
  ASSERT_EQ(scaled.model.anchors.size(), plain.model.anchors.size());
  int stiffened = 0, kept = 0;
  for (std::size_t k = 0; k < plain.model.anchors.size(); ++k) {
    const Anchor& a = plain.model.anchors[k];
    const double area = plain.model.mass_kg[a.node] / (p.density_kg_m3 * p.thickness_m);
    const double factor = std::max(1.0, area / p.anchor_area_m2);
    EXPECT_NEAR(scaled.model.anchors[k].ks, factor * a.ks, 1e-12);
    EXPECT_EQ(scaled.model.anchors[k].node, a.node);
    (factor > 1.0 ? stiffened : kept) += 1;
  }
  EXPECT_GT(stiffened, 0);
  EXPECT_GT(kept, 0);
}

// The harmonic field on the test face with the lips' pins `lips`: every pin where asked,
// the discrete Laplace equation at every free node, and each inner point's anchors on
// the frames whose mean level is its weight times kBlendSteps (the lift frame's for a
// negative weight). The mesh's edge adjacency comes back for the band's check.
std::vector<std::vector<std::pair<int, double>>> expect_harmonic_weights(const SurfaceMesh& mesh,
                                                                         FaceSkinParams p,
                                                                         const Vec3& lips) {
  p.lip_weights = lips;
  const FaceSkin skin = build_face_skin(mesh, p);
  std::map<std::pair<int, int>, int> uses;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++uses[std::minmax(t[k], t[(k + 1) % 3])];
  // The slit: the boundary loop through the corners (corner distance 0).
  std::vector<std::vector<int>> boundary(mesh.vertex_count());
  for (const auto& [e, n] : uses) {
    if (n != 1) continue;
    boundary[e.first].push_back(e.second);
    boundary[e.second].push_back(e.first);
  }
  std::vector<char> slit(mesh.vertex_count(), 0);
  std::vector<int> stack;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    if (skin.corner_distance_m[i] == 0.0) {
      slit[i] = 1;
      stack.push_back(i);
    }
  }
  EXPECT_EQ(stack.size(), 2u);  // the two mouth corners
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : boundary[v]) {
      if (!slit[w]) {
        slit[w] = 1;
        stack.push_back(w);
      }
    }
  }
  std::vector<std::vector<std::pair<int, double>>> adj(mesh.vertex_count());
  for (const auto& [a, b] : mesh_edges(mesh)) {
    const double len = (mesh.vertices_W[a] - mesh.vertices_W[b]).norm();
    adj[a].emplace_back(b, len);
    adj[b].emplace_back(a, len);
  }
  int pinned0 = 0, pinned1 = 0, on_slit = 0, free = 0;
  double worst_residual = 0.0;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    const double w = skin.mandible_weight[i];
    const bool lower = mesh.region[i] == FaceRegion::kLower;
    const double d = skin.parting_distance_m[i];
    EXPECT_GE(w, std::min(0.0, lips.minCoeff()));
    EXPECT_LE(w, 1.0);
    if (slit[i]) {  // the lips' ramp from the corner's weight to the lip's
      const double lip = lower ? p.lip_weights.z() : p.lip_weights.x();
      const double t = std::min(1.0, skin.corner_distance_m[i] / p.corner_radius_m);
      EXPECT_NEAR(w, p.lip_weights.y() + (lip - p.lip_weights.y()) * t, 1e-12);
      ++on_slit;
    } else if (!lower && d > p.harmonic_upper_m) {
      EXPECT_EQ(w, 0.0);
      ++pinned0;
    } else if (lower && d > p.harmonic_lower_m) {
      EXPECT_EQ(w, p.harmonic_lower_w);
      ++pinned1;
    } else {
      double sum = 0.0, scale = 0.0;
      for (const auto& [j, len] : adj[i]) {
        sum += (skin.mandible_weight[j] - w) / len;
        scale += 1.0 / len;
      }
      worst_residual = std::max(worst_residual, std::abs(sum) / scale);
      ++free;
    }
  }
  std::printf(
      "harmonic weights: %d pinned at 0, %d at 1, %d on the slit, %d free; worst "
      "residual %.2e\n",
      pinned0, pinned1, on_slit, free, worst_residual);
  EXPECT_GT(pinned0, 50);
  EXPECT_GT(pinned1, 20);
  EXPECT_GT(on_slit, 10);
  EXPECT_GT(free, 50);
  EXPECT_LT(worst_residual, 1e-9);
  // Anchors: per (node, inner point) the frames' mean level is w K, on neighbouring
  // levels; the own inner point's anchors of node i.
  int lifted = 0;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    double ks = 0.0, level = 0.0;
    for (const Anchor& a : skin.model.anchors) {
      if (a.node != i || (a.p_BQ - skin.inner_W[i]).norm() > 1e-12) continue;
      ks += a.ks;
      level += a.ks * blend_level(a.body).value();
      lifted += a.body == blend_body(kLowestBlendLevel);
    }
    EXPECT_NEAR(level / ks, skin.mandible_weight[i] * kBlendSteps, 1e-9) << i;
  }
  const double lowest = *std::min_element(skin.mandible_weight.begin(), skin.mandible_weight.end());
  EXPECT_EQ(lifted > 0, lowest < 0.0);
  if (lips.x() < 0.0 && p.corner_radius_m < 0.01) {
    EXPECT_EQ(lowest, lips.x());  // the lip's pin
  }
  return adj;
}

TEST(FaceSkin, HarmonicWeightsArePinnedWhereAskedAndHarmonicElsewhere) {
  const SurfaceMesh mesh = test_face();
  FaceSkinParams p;
  p.blend_field = BlendField::kHarmonic;
  p.harmonic_upper_m = 0.02;
  p.harmonic_lower_m = 0.015;
  p.corner_radius_m = 0.03;
  p.harmonic_lower_w = 0.8;
  p.lip_weights = Vec3(0.1, 0.4, 0.7);
  const auto adj = expect_harmonic_weights(mesh, p, p.lip_weights);
  // A lifted upper lip (a negative pin, on the lift frame) is a pin like any other,
  // reached 5 mm from the corners.
  FaceSkinParams lifted = p;
  lifted.corner_radius_m = 0.005;
  expect_harmonic_weights(mesh, lifted, Vec3(kLowestMandibleWeight, 0.4, 0.7));
  // The band field does not satisfy it: the check can fail.
  p.blend_field = BlendField::kBand;
  const FaceSkin band = build_face_skin(mesh, p);
  double band_residual = 0.0;
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    double sum = 0.0, scale = 0.0;
    for (const auto& [j, len] : adj[i]) {
      sum += (band.mandible_weight[j] - band.mandible_weight[i]) / len;
      scale += 1.0 / len;
    }
    band_residual = std::max(band_residual, std::abs(sum) / scale);
  }
  EXPECT_GT(band_residual, 1e-3);
}

TEST(FaceSkin, AtRestTheForcesVanish) {
  const FaceSkin skin = build_face_skin(test_face(), FaceSkinParams{});
  AllBodyKinematics bodies;
  StaticBodies().kinematics(0.0, bodies);
  Eigen::VectorXd f(skin.initial.x_W.size());
  compute_net_forces(skin.model, bodies, skin.initial.x_W.data(), skin.initial.v_W.data(),
                     f.data());
  EXPECT_LT(f.cwiseAbs().maxCoeff(), 1e-12);
}

TEST(FaceSkin, LipSealJoinsFacingLipVerticesOnly) {
  FaceSkinParams p;
  p.lip_seal_ks = 20.0;
  const SurfaceMesh mesh = test_face();
  const FaceSkin skin = build_face_skin(mesh, p);
  EXPECT_EQ(skin.seal_springs, 7);
  for (const auto& [u, l] : skin.lip_pairs) {
    EXPECT_EQ(mesh.region[u], FaceRegion::kUpper);
    EXPECT_EQ(mesh.region[l], FaceRegion::kLower);
    EXPECT_LT((mesh.vertices_W[u] - mesh.vertices_W[l]).norm(), 1e-12);
  }
}

TEST(FaceSkin, WeldingDuplicateSeamVerticesGivesTheSameLattice) {
  const SurfaceMesh mesh = test_face();
  // Write the column x = 0 twice, faces left of it using one copy, right the other.
  SurfaceMesh seamed = mesh;
  std::vector<int> copy_of(mesh.vertex_count(), -1);
  for (int i = 0; i < mesh.vertex_count(); ++i) {
    if (std::abs(mesh.vertices_W[i].x()) < 1e-12) {
      copy_of[i] = seamed.vertex_count();
      seamed.vertices_W.push_back(mesh.vertices_W[i]);
      seamed.region.push_back(mesh.region[i]);
    }
  }
  for (auto& t : seamed.triangles) {
    const double cx =
        (mesh.vertices_W[t[0]].x() + mesh.vertices_W[t[1]].x() + mesh.vertices_W[t[2]].x()) / 3;
    if (cx <= 0) continue;
    for (int& v : t) {
      if (copy_of[v] >= 0) v = copy_of[v];
    }
  }
  ASSERT_GT(seamed.vertex_count(), mesh.vertex_count());
  weld_vertices(seamed, 1e-9);
  EXPECT_EQ(seamed.vertex_count(), mesh.vertex_count());
  const FaceSkin a = build_face_skin(mesh, FaceSkinParams{});
  const FaceSkin b = build_face_skin(seamed, FaceSkinParams{});
  EXPECT_TRUE(a.model == b.model);  // same order too: welding keeps the first copy
}

}  // namespace
}  // namespace jawsim
