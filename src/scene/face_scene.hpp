#pragma once
// The scene's "face" object: the face mesh and the two-layer skin parameters.

#include "jawsim/face/face_skin.hpp"
#include "jawsim/mesh/triangle_mesh.hpp"
#include "json_reader.hpp"

#include <filesystem>
#include <vector>

namespace jawsim {

/// Reads "face", loads its mesh (paths relative to scene_dir; default the bundled
/// assets/meshes/face.glb) and builds the two-layer skin.
/// `eyes` receives the objects of the "eyes" mesh (skull-fixed eyeballs), or is cleared
/// when the key is absent.
FaceSkin read_face(const JsonReader& face, const std::filesystem::path& scene_dir,
                   const Vec3& gravity, std::vector<TriangleMesh>& eyes);

}  // namespace jawsim
