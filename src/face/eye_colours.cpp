#include "jawsim/face/eye_colours.hpp"

namespace jawsim {

EyePart eye_part_of(const std::string& object_name) {
  const auto has = [&](const char* word) { return object_name.find(word) != std::string::npos; };
  if (has("pupil")) return EyePart::kPupil;
  if (has("iris")) return EyePart::kIris;
  if (has("caruncle")) return EyePart::kCaruncle;
  return EyePart::kSclera;
}

std::array<float, 3> eye_part_rgb(EyePart part) {
  switch (part) {
    case EyePart::kPupil: return {0.03f, 0.03f, 0.03f};
    case EyePart::kIris: return {0.33f, 0.22f, 0.13f};
    case EyePart::kCaruncle: return {0.80f, 0.50f, 0.49f};
    case EyePart::kSclera: break;
  }
  return {0.93f, 0.91f, 0.87f};
}

}  // namespace jawsim
