#pragma once
/// \file face_skin.hpp
/// The two-layer face of Guedukbay's model, built from a surface mesh.
///
/// Outer layer: one lattice node per mesh vertex, joined by
///   - edge springs along every mesh edge (the membrane), and
///   - flap springs between the two vertices opposite each interior edge: they resist
///     the hinge motion of two triangles about their shared edge, i.e. folding, which
///     edge springs alone allow at no cost.
/// Inner layer: a copy of each vertex thickness_m below it along the inward normal,
/// fixed in the skull or the mandible. Each outer node is tied to the inner points of
/// itself and of its one-ring neighbours (a prism shell): the spring to its own inner
/// point holds the depth, the slanted ones give the tangential stiffness that a single
/// normal spring lacks.
/// Parting line: the mesh edges that join an upper-face vertex to a lower-face one (the
/// mouth slit is cut, so it has none). Inner points within blend_width_m of it (distance
/// along the surface) are shared by both bodies with a mandible weight w, a C1
/// smoothstep of the signed distance: each is fixed in the rigid frame that has moved
/// the fraction w of the way from the skull to the mandible (blend_frames.hpp), so the
/// inner layer follows the jaw's arc and the outer layer spans the gap between the two
/// inner pieces smoothly instead of tearing along the line.

#include "jawsim/lattice/skin_model.hpp"
#include "jawsim/lattice/skin_state.hpp"
#include "jawsim/mesh/surface_mesh.hpp"

#include <array>
#include <utility>
#include <vector>

namespace jawsim {

/// How an inner point in the blend band follows the two bodies (blend_frames.hpp).
enum class BlendPath {
  kArc,    ///< carried by the rigid frame that has moved the fraction w of the jaw's motion
  kChord,  ///< tied to the skull and the mandible with (1 - w) and w of the stiffness:
           ///< at rest on the chord between the two, which cuts inside the opened jaw
};

/// Which frames carry the inner points under the mandible (blend_frames.hpp).
enum class SubmentalFrames {
  kTurn,       ///< every blended point turns about the hinge (X_SB(w))
  kTranslate,  ///< below translate_top_m the frames blend toward T(w), which only translate
               ///< with the chin point, fully so below translate_bottom_m
};

/// How the mandible weight w varies over the face (face_skin.cpp).
enum class BlendField {
  kBand,      ///< smoothstep of the distance to the parting line over +-blend_width_m
  kHarmonic,  ///< harmonic (discrete Laplace) between the skull-held and the jaw-held nodes
};

/// The lowest mandible weight an inner point can have: the lift frame's
/// (blend_frames.hpp), kLowestBlendLevel / kBlendSteps = -1/8.
inline constexpr double kLowestMandibleWeight =
    static_cast<double>(kLowestBlendLevel) / kBlendSteps;

struct FaceSkinParams {
  double thickness_m = 0.008;              ///< inner layer depth below the outer, m, > 0
  double density_kg_m3 = 1050.0;           ///< soft tissue, kg/m^3, > 0 (node mass = rho t A / 3)
  double edge_ks = 60.0;                   ///< edge springs, N/m
  double edge_kd = 0.002;                  ///< N s/m
  double bend_ks = 6.0;                    ///< flap springs, N/m
  double bend_kd = 0.0;                    ///< N s/m
  double anchor_ks = 4.0;                  ///< each outer-to-inner spring, N/m
  double anchor_kd = 0.0;                  ///< N s/m
  double blend_width_m = 0.025;            ///< half-width of the band where anchors blend, m, > 0
  BlendPath blend_path = BlendPath::kArc;  ///< how blended inner points follow the jaw
  /// Mouth-corner region: within this surface distance of a mouth corner the mandible
  /// weight is drawn toward 1/2 (corner_blend), m, >= 0 (0: off).
  double corner_radius_m = 0.0;
  /// kHarmonic: w = 0 on upper-face nodes farther than harmonic_upper_m from the parting
  /// line, 1 on lower-face nodes farther than harmonic_lower_m, the corner ramp on the
  /// mouth slit's nodes (with corner_radius_m > 0), and in between the solution of the
  /// discrete Laplace equation sum_j (w_j - w_i) / l_ij = 0 (edge weights 1 / length):
  /// the smoothest field between the pinned values, so the jaw's travel is spread over
  /// all the free skin instead of a band 2 blend_width_m wide.
  BlendField blend_field = BlendField::kBand;
  double harmonic_upper_m = 0.045;  ///< m, > 0
  double harmonic_lower_m = 0.030;  ///< m, > 0
  /// kHarmonic: the value of the lower pins, in [0, 1]. Below 1 the chin and the jaw
  /// line lag the mandible (the skin slides over the bone) and their w matches the lower
  /// lip's, so the lip does not roll over the skin under it (w falling from the lip down
  /// the chin means the lip moves farther down than the skin below it: a fold).
  double harmonic_lower_w = 1.0;
  /// kHarmonic: the mouth slit's pinned weights (upper lip, corner, lower lip), each in
  /// [0, 1]: a node of the slit at corner distance d has
  ///   w = w_corner + (w_lip - w_corner) min(1, d / corner_radius_m),
  /// the lip's value from corner_radius_m on. (0, 1/2, 1) is corner_blend's ramp.
  Vec3 lip_weights{0.0, 0.5, 1.0};
  /// Modiolus (the knot of muscle at each mouth corner): edge springs whose ends lie on
  /// average within modiolus_radius_m of a corner are stiffer by the factor
  ///   1 + (modiolus_edge_scale - 1)(1 - d / modiolus_radius_m),
  /// so the corner's neighbourhood moves nearly as one piece and the slit's end does not
  /// concentrate the stretch in its first edges (as at a crack tip). m, >= 0 (0: off).
  double modiolus_radius_m = 0.0;
  double modiolus_edge_scale = 1.0;  ///< >= 1
  /// Anchors in proportion to area: every anchor spring of a node whose lumped area A
  /// (a third of each incident triangle) exceeds anchor_area_m2 is stiffer by the factor
  /// A / anchor_area_m2. A node's gravity sag is about m g / k with m = rho t A, so large
  /// cells (the head's scalp, up to 4 x the face's cells) sag in proportion to their
  /// area unless their anchors grow with it, as the tissue that ties skin to bone does.
  /// m^2, >= 0 (0: off, every anchor anchor_ks).
  double anchor_area_m2 = 0.0;
  /// Frames under the mandible: with kTranslate an inner point at rest height y (head
  /// frame) is carried by the split (1 - tau) X_SB(w) + tau T(w) of the turning and the
  /// translating frame of its weight w, tau a smoothstep from 0 at y = translate_top_m to
  /// 1 at y = translate_bottom_m: the submental and neck skin moves down and back with
  /// the chin point in proportion to w instead of swinging about the hinge into the
  /// neck. kTurn (default): tau = 0 everywhere.
  SubmentalFrames submental_frames = SubmentalFrames::kTurn;
  double translate_top_m = -0.070;     ///< y where tau starts to rise, m
  double translate_bottom_m = -0.090;  ///< y where tau reaches 1, m, < translate_top_m
  /// The jaw point C whose displacement the translating frames take a fraction of (the
  /// chin: menton of the bundled mandible), head frame at rest, m.
  Vec3 chin_point_m{0.0, -0.080, 0.076};
  /// Neck frames (kTranslate only): below neck_top_m the translating share of an inner
  /// point blends toward the neck frames N(w) = [I | w diag(neck_scale) d_C] (a smoothstep
  /// sigma in the rest height, fully so below neck_bottom_m), each component (x, y, z,
  /// head frame) of the chin's displacement scaled. With (1, s_y, 0) the neck's front
  /// descends with the chin without its backward swing: at 38 deg the chin goes 36 mm
  /// down and 57 mm back, and the throat's skin, carried back by w times that, closed up
  /// against the side of the neck (held by the skull) and folded there. Off while
  /// neck_scale is (1, 1, 1) (N = T). Each component >= 0.
  Vec3 neck_scale{1.0, 1.0, 1.0};
  double neck_top_m = -0.095;         ///< y where sigma starts to rise, m
  double neck_bottom_m = -0.115;      ///< y where sigma reaches 1, m, < neck_top_m
  double lip_seal_ks = 0.0;           ///< springs across the mouth slit (rest: the lips' gap), N/m
  double lip_seal_max_gap_m = 0.002;  ///< lips farther apart at rest are not sealed, m
  double node_damping = 0.01;         ///< N s/m
  Vec3 gravity = Vec3::Zero();        ///< m/s^2
};

struct FaceSkin {
  SkinModel model;
  SkinState initial;
  std::vector<std::array<int, 3>> triangles;  ///< outer layer faces (node indices)
  std::vector<Vec3> inner_W;                  ///< inner layer points at t = 0
  std::vector<double> mandible_weight;        ///< per node: 0 follows the skull, 1 the mandible
  std::vector<double> parting_distance_m;     ///< per node: surface distance to the parting line
  std::vector<double> corner_distance_m;      ///< per node: surface distance to a mouth corner
  /// per node: the share tau of its inner point's anchors on the translating frames
  std::vector<double> translate_share;
  Vec3 translate_point_S = Vec3::Zero();  ///< chin point C for BodyMotion, skull frame, m
  /// per node: the share sigma of its inner point's translating anchors on the neck frames
  std::vector<double> neck_share;
  Vec3 neck_scale_S = Vec3::Ones();            ///< the neck frames' factor on each component of d_C
  std::vector<std::pair<int, int>> lip_pairs;  ///< sealed (upper, lower) lip vertices
  BlendPath blend_path = BlendPath::kArc;      ///< how the blended inner points move
  int edge_springs = 0;
  int flap_springs = 0;
  int seal_springs = 0;
};

/// Builds the two-layer skin. The mesh must be welded (no duplicate vertices apart from
/// a cut such as the mouth slit) and carry a region per vertex.
FaceSkin build_face_skin(const SurfaceMesh& mesh, const FaceSkinParams& params);

/// C1 blend weight toward the mandible from the signed surface distance s to the parting
/// line (s > 0 on the lower face): smoothstep over [-width, width].
double mandible_blend(double signed_distance_m, double width_m);

/// The mouth-corner region: the mandible weight w of a node at surface distance d from
/// the nearest mouth corner, drawn toward 1/2 within radius R:
///   w' = 1/2 + (w - 1/2) d / R,
/// unchanged for d >= R or R = 0 (continuous, with a kink at d = R). At the corner both
/// lips then move half way with the jaw, and along the slit the two lips' weights part
/// at a constant rate 1/R instead of jumping apart within the first edge. Linear rather
/// than a smoothstep: a smoothstep's slope peaks at R/2 at 1.5 / R, and the lip tore
/// there. With R over the half-width of the mouth the lips' middles no longer reach 0
/// and 1 (R = 0.04 m, eat.json's band setting before the harmonic field: w = 0.19 and
/// 0.81 at 24.7 mm).
double corner_blend(double w, double corner_distance_m, double radius_m);

}  // namespace jawsim
