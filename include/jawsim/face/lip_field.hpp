#pragma once
/// \file lip_field.hpp
/// Where a face's lips are, for colour: the renderer's lip colour and the glTF export's
/// per-vertex lip field (which the viewer page turns into the same colour). A heuristic
/// from the rest shape alone; the lattice does not use it.

#include "jawsim/lattice/body.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace jawsim {

/// Lip field per skin node from the rest positions: below 1 inside the lip ellipse. The
/// mouth is the shortest boundary loop of the sheet when it has at least two (the face
/// sheet has the outer rim and the mouth slit); none, kNoLip everywhere. With the
/// loop's centre c and half width a (largest |x - c_x| on it), a node at (x, y) with
/// s = (x - c_x) / a and d = (y - c_y) / h, h = 0.36 a above the slit and 0.42 a below
/// (vermilion heights of about 9 and 10 mm for the 49 mm mouth), has the field
/// s^2 + d^2 (at most kNoLip); nodes more than a behind the loop (inside the mouth of a
/// closed sheet) kNoLip. A heuristic for colour only: the renderer (and the viewer page) blends the
/// lip colour in per fragment by 1 - smoothstep(kLipEdges[0], kLipEdges[1], field), so the
/// vermilion border is a smooth curve at any mesh resolution.
std::vector<float> lip_field(const Eigen::VectorXd& rest_x_W,
                             const std::vector<std::array<int, 3>>& triangles);
inline constexpr float kNoLip = 2.0f;
inline constexpr double kLipEdges[2] = {0.75, 1.0};
/// The lips' default colour (linear RGB): the offscreen renderer's and the glTF export's.
inline constexpr std::array<float, 3> kLipRgb{0.74f, 0.38f, 0.40f};
/// The lip colour's share at a lip field value: 1 - smoothstep(kLipEdges, field).
float lip_weight_of(float field);
/// lip_field, or empty when no node lies inside the lips (a sheet without a mouth).
std::vector<float> lip_field_if_any(const Eigen::VectorXd& rest_x_W,
                                    const std::vector<std::array<int, 3>>& triangles);

}  // namespace jawsim
