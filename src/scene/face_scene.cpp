#include "face_scene.hpp"

#include "jawsim/base/install_paths.hpp"
#include "jawsim/face/face_mesh.hpp"
#include "jawsim/lattice/convex_pieces.hpp"
#include "jawsim/scene/scene.hpp"

namespace jawsim {

namespace fs = std::filesystem;

namespace {

fs::path resolve(const JsonReader& r, const char* key, const fs::path& scene_dir,
                 const fs::path& fallback) {
  auto p = r.find(key);
  if (!p) return fallback;
  const fs::path given = p->as_string();
  if (given.empty()) p->fail("expected a file path, got an empty string");
  return given.is_absolute() ? given : scene_dir / given;
}

FaceMeshSource read_source(const JsonReader& r, const fs::path& scene_dir) {
  FaceMeshSource src;
  src.mesh_file = resolve(r, "mesh", scene_dir, asset_dir() / "meshes" / "face.glb");
  src.regions_file = resolve(r, "regions_file", scene_dir, {});
  if (auto how = r.find("regions")) {
    src.regions = how->as_choice<RegionSource>("region source",
                                               {{"auto", RegionSource::kAuto},
                                                {"skin_weights", RegionSource::kSkinWeights},
                                                {"sidecar", RegionSource::kSidecar},
                                                {"parting_plane", RegionSource::kPartingPlane}});
  }
  if (auto plane = r.find("parting_plane")) {
    plane->expect_object({"point_m", "normal"});
    src.plane_point_W = plane->vec3("point_m", src.plane_point_W);
    src.plane_normal_W = plane->vec3("normal", src.plane_normal_W);
    if (src.plane_normal_W.norm() < 1e-12) plane->at("normal").fail("must be a non-zero vector");
  } else if (src.regions == RegionSource::kPartingPlane) {
    throw InputError(r.file(), r.child_path("parting_plane"),
                     "required when regions is 'parting_plane'");
  }
  src.weld_tolerance_m = r.number("weld_tolerance_m", src.weld_tolerance_m, Range::kNonNegative);
  return src;
}

FaceSkinParams read_params(const JsonReader& r, const Vec3& gravity) {
  FaceSkinParams p;
  p.thickness_m = r.number("thickness_m", p.thickness_m, Range::kPositive);
  p.density_kg_m3 = r.number("density_kg_m3", p.density_kg_m3, Range::kPositive);
  p.edge_ks = r.number("edge_ks", p.edge_ks, Range::kNonNegative);
  p.edge_kd = r.number("edge_kd", p.edge_kd, Range::kNonNegative);
  p.bend_ks = r.number("bend_ks", p.bend_ks, Range::kNonNegative);
  p.bend_kd = r.number("bend_kd", p.bend_kd, Range::kNonNegative);
  p.anchor_ks = r.number("anchor_ks", p.anchor_ks, Range::kPositive);
  p.anchor_kd = r.number("anchor_kd", p.anchor_kd, Range::kNonNegative);
  p.blend_width_m = r.number("blend_width_m", p.blend_width_m, Range::kPositive);
  if (auto path = r.find("blend_path")) {
    p.blend_path = path->as_choice<BlendPath>(
        "blend path", {{"arc", BlendPath::kArc}, {"chord", BlendPath::kChord}});
  }
  p.corner_radius_m = r.number("corner_radius_m", p.corner_radius_m, Range::kNonNegative);
  if (auto field = r.find("blend_field")) {
    p.blend_field = field->as_choice<BlendField>(
        "blend field", {{"band", BlendField::kBand}, {"harmonic", BlendField::kHarmonic}});
  }
  p.harmonic_upper_m = r.number("harmonic_upper_m", p.harmonic_upper_m, Range::kPositive);
  p.harmonic_lower_m = r.number("harmonic_lower_m", p.harmonic_lower_m, Range::kPositive);
  p.harmonic_lower_w = r.number("harmonic_lower_w", p.harmonic_lower_w, Range::kNonNegative);
  if (p.harmonic_lower_w > 1.0) r.at("harmonic_lower_w").fail("must be in [0, 1]");
  p.lip_weights = r.vec3("lip_weights", p.lip_weights);
  if (!(p.lip_weights.minCoeff() >= kLowestMandibleWeight && p.lip_weights.maxCoeff() <= 1.0)) {
    r.at("lip_weights").fail("each weight (upper lip, corner, lower lip) must be in [-0.125, 1]");
  }
  p.modiolus_radius_m = r.number("modiolus_radius_m", p.modiolus_radius_m, Range::kNonNegative);
  p.modiolus_edge_scale = r.number("modiolus_edge_scale", p.modiolus_edge_scale, Range::kPositive);
  if (p.modiolus_edge_scale < 1.0) r.at("modiolus_edge_scale").fail("must be >= 1");
  p.anchor_area_m2 = r.number("anchor_area_m2", p.anchor_area_m2, Range::kNonNegative);
  if (auto frames = r.find("submental_frames")) {
    p.submental_frames = frames->as_choice<SubmentalFrames>(
        "submental frames",
        {{"turn", SubmentalFrames::kTurn}, {"translate", SubmentalFrames::kTranslate}});
  }
  p.translate_top_m = r.number("translate_top_m", p.translate_top_m, Range::kAny);
  p.translate_bottom_m = r.number("translate_bottom_m", p.translate_bottom_m, Range::kAny);
  if (!(p.translate_bottom_m < p.translate_top_m)) {
    (r.has("translate_bottom_m") ? r.at("translate_bottom_m") : r.at("translate_top_m"))
        .fail("translate_bottom_m must be below translate_top_m");
  }
  p.chin_point_m = r.vec3("chin_point_m", p.chin_point_m);
  p.neck_scale = r.vec3("neck_scale", p.neck_scale);
  if (!(p.neck_scale.minCoeff() >= 0.0))
    r.at("neck_scale").fail("each factor (x, y, z) must be >= 0");
  p.neck_top_m = r.number("neck_top_m", p.neck_top_m, Range::kAny);
  p.neck_bottom_m = r.number("neck_bottom_m", p.neck_bottom_m, Range::kAny);
  if (!(p.neck_bottom_m < p.neck_top_m)) {
    (r.has("neck_bottom_m") ? r.at("neck_bottom_m") : r.at("neck_top_m"))
        .fail("neck_bottom_m must be below neck_top_m");
  }
  p.lip_seal_ks = r.number("lip_seal_ks", p.lip_seal_ks, Range::kNonNegative);
  p.lip_seal_max_gap_m = r.number("lip_seal_max_gap_m", p.lip_seal_max_gap_m, Range::kPositive);
  p.node_damping = r.number("node_damping", p.node_damping, Range::kNonNegative);
  p.gravity = gravity;
  return p;
}

// "bone_contact": the skin's nodes pushed out of the mandible (bone_contact.hpp), its
// mesh cut into wedges along the arch (convex_pieces.hpp). Off unless the key is given.
void read_bone_contact(const JsonReader& r, const JawGeometry* jaw, FaceSkin& skin,
                       std::vector<std::string>& warnings) {
  r.expect_object(
      {"ks_N_m", "smooth_m", "round_m", "margin_m", "reach_m", "pieces", "bands", "directions"});
  if (!jaw || jaw->mandible.empty())
    r.fail("needs a 'jaw' with a mandible mesh: the skin contacts that bone");
  const double ks = r.number("ks_N_m", kDefaultBoneContactKs, Range::kPositive);
  const double reach = r.number("reach_m", 0.05, Range::kNonNegative);
  const double smooth = r.number("smooth_m", 0.002, Range::kNonNegative);
  const double round = r.number("round_m", 0.0, Range::kNonNegative);  // 0: exact pieces
  WedgeSlicing slicing;
  slicing.margin_m = r.number("margin_m", 0.002, Range::kNonNegative);
  slicing.pieces = r.integer("pieces", slicing.pieces, 1, 256);
  slicing.bands = r.integer("bands", slicing.bands, 1, 64);
  slicing.directions = r.integer("directions", slicing.directions, 6, 4096);
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (const TriangleMesh& m : jaw->mandible) {  // one point set: the pieces span all shells
    const int base = static_cast<int>(vertices.size());
    vertices.insert(vertices.end(), m.vertices.begin(), m.vertices.end());
    for (const auto& t : m.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  // The mandible's body frame is the head frame at t = 0 (BodyMotion convention), in
  // which the rig's meshes are given.
  skin.model.bone_contact =
      make_bone_contact(wedge_pieces(vertices, triangles, BodyId::kMandible, slicing),
                        skin.initial.x_W, ks, reach, smooth, round);
  // A few pairs are expected: a piece's hull fills concave spots of the bone (beside the
  // molars, over the ramus; 45 pairs of 3693 tested nodes on head.glb, eat.json's
  // setting). Warn when they are more than 2 % of the tested nodes, i.e. when the
  // pieces are too coarse or the margin too wide for the skin.
  const BoneContact& c = skin.model.bone_contact;
  if (c.excluded_at_rest > 0.02 * static_cast<double>(c.nodes.size())) {
    warnings.push_back(r.file() + ": " + r.path() + ": " + std::to_string(c.excluded_at_rest) +
                       " (node, piece) pairs have the node inside the piece at rest and are "
                       "left out of the contact (lower margin_m or use more pieces)");
  }
}

}  // namespace

FaceSkin read_face(const JsonReader& r, const fs::path& scene_dir, const Vec3& gravity,
                   std::vector<TriangleMesh>& eyes, const JawGeometry* jaw,
                   std::vector<std::string>& warnings) {
  r.expect_object({"mesh",
                   "regions",
                   "regions_file",
                   "parting_plane",
                   "weld_tolerance_m",
                   "thickness_m",
                   "density_kg_m3",
                   "edge_ks",
                   "edge_kd",
                   "bend_ks",
                   "bend_kd",
                   "anchor_ks",
                   "anchor_kd",
                   "blend_width_m",
                   "blend_path",
                   "corner_radius_m",
                   "lip_seal_ks",
                   "lip_seal_max_gap_m",
                   "node_damping",
                   "eyes",
                   "blend_field",
                   "harmonic_upper_m",
                   "harmonic_lower_m",
                   "harmonic_lower_w",
                   "lip_weights",
                   "modiolus_radius_m",
                   "modiolus_edge_scale",
                   "anchor_area_m2",
                   "submental_frames",
                   "translate_top_m",
                   "translate_bottom_m",
                   "chin_point_m",
                   "neck_scale",
                   "neck_top_m",
                   "neck_bottom_m",
                   "bone_contact"});
  const FaceMeshSource src = read_source(r, scene_dir);
  eyes.clear();
  if (r.has("eyes")) {
    // Eyeballs ride the skull: any mesh file, every object kept (named pupil, iris or
    // sclera for the renderer's colours).
    eyes = load_mesh_objects(resolve(r, "eyes", scene_dir, {}), r.file(), r.child_path("eyes"));
  }
  const FaceSkinParams params = read_params(r, gravity);
  const std::string where = r.has("mesh") ? r.child_path("mesh") : r.path();
  FaceSkin skin = build_face_skin(load_face_mesh(src, r.file(), where), params);
  if (auto contact = r.find("bone_contact")) read_bone_contact(*contact, jaw, skin, warnings);
  return skin;
}

}  // namespace jawsim
