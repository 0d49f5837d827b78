#pragma once
/// \file eye_colours.hpp
/// The eye meshes' colours by object name (skin.face.eyes: the bundled eyes.obj holds per
/// eye a pupil, an iris, a sclera and a caruncle), shared by the offscreen renderer and
/// the glTF export so that both paint an eye alike.

#include <array>
#include <string>

namespace jawsim {

/// What an eye object is, from its name: "pupil", "iris" or "caruncle" in it picks that
/// part; any other name is sclera (an eyeball mesh of the user's own).
enum class EyePart { kSclera, kIris, kPupil, kCaruncle };
EyePart eye_part_of(const std::string& object_name);

/// Linear RGB of each part: a white sclera, a brown iris, a black pupil and the
/// caruncle's pink (the mucosa in the fissure's medial corner, a little paler than the
/// lips' kLipRgb).
std::array<float, 3> eye_part_rgb(EyePart part);

}  // namespace jawsim
