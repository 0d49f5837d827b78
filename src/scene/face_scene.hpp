#pragma once
// The scene's "face" object: the face mesh and the two-layer skin parameters.

#include "jawsim/face/face_skin.hpp"
#include "jawsim/mesh/triangle_mesh.hpp"
#include "jawsim/rig/jaw_rig_spec.hpp"
#include "json_reader.hpp"

#include <filesystem>
#include <vector>

namespace jawsim {

/// Reads "face", loads its mesh (paths relative to scene_dir; default the bundled
/// assets/meshes/face.glb) and builds the two-layer skin.
/// `eyes` receives the objects of the "eyes" mesh (skull-fixed eyeballs), or is cleared
/// when the key is absent. `jaw`: the rig's meshes (null without a jaw), for
/// "bone_contact"; notes for the user go to `warnings`.
FaceSkin read_face(const JsonReader& face, const std::filesystem::path& scene_dir,
                   const Vec3& gravity, std::vector<TriangleMesh>& eyes, const JawGeometry* jaw,
                   std::vector<std::string>& warnings);

/// k_c of skin.face.bone_contact when ks_N_m is not given, N/m.
inline constexpr double kDefaultBoneContactKs = 2000.0;

}  // namespace jawsim
