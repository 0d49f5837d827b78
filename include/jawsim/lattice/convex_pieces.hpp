#pragma once
/// \file convex_pieces.hpp
/// A bone mesh cut into convex pieces for bone_contact.hpp: wedges along its arch, each
/// bounded by a discrete orientation polytope (k-DOP) of its vertices.
///
/// Slicing. The mandible is a U open toward the back, its rami rising at the ends.
/// Seen from above, about a vertical axis through the hinge midpoint (the head frame's
/// origin), its points sweep an angle phi = atan2(x, z) from about -105 deg (right
/// condyle) through 0 (chin) to +105 deg; equal wedges of phi follow the arch, so each
/// holds a short, nearly straight stretch of the body (or a strip of the flat ramus),
/// whose convex hull departs little from the bone. Every triangle with a vertex in a
/// wedge brings all three vertices to it, so neighbouring pieces overlap by one ring of
/// triangles and no stretch of the surface between two wedges is left uncovered.
/// Each wedge is also cut into equal height bands (Y): a wedge of the mandible's back
/// holds the body low down and the coronoid process or the condyle high up, and the
/// hull of both would fill the cheek between them (measured on the head at rest with
/// one band: 109 skin nodes inside a piece grown by 2 mm, in the buccal vestibule beside
/// the molars and over the ramus).
///
/// Piece. For the wedge's points P and a set of unit directions u_k, the half-spaces
///   u_k . p <= max_{q in P} u_k . q + margin
/// bound a convex polytope containing conv(P) (each plane supports it), which tends to
/// conv(P) as the directions fill the sphere: with a largest angle theta between any
/// direction and its nearest u_k it exceeds conv(P) by at most about
/// extent * (1 - cos theta) at a corner and by nothing on a face whose normal is one of
/// the u_k. Directions: a Fibonacci sphere of `directions` points (nearly even spacing,
/// about sqrt(4 pi / N) rad apart, 18 deg at 128; every direction within 12.8 deg of one), the six
/// axes (so the box of the piece is read off its planes) and the wedge's two side normals. Why not
/// the exact hull: its face count grows with the mesh (every facet of the curved surface is one),
/// whereas a k-DOP's is fixed, and the looseness is below the margin the contact keeps anyway; it
/// needs no hull library in this stage (Bullet stays in its adapters).

#include "jawsim/lattice/bone_contact.hpp"

#include <array>
#include <vector>

namespace jawsim {

struct WedgeSlicing {
  Vec3 axis_point_B = Vec3::Zero();  ///< a point of the vertical (Y) slicing axis, m
  int pieces = 16;                   ///< wedges over the points' angular range, >= 1
  int bands = 3;                     ///< equal height bands each wedge is cut into, >= 1
  int directions = 128;              ///< Fibonacci directions per piece, >= 1
  double margin_m = 0.0;             ///< added to every plane offset, m (may be < 0)
};

/// Convex pieces of the mesh (vertices in body frame B, triangles as index triples),
/// fixed in `body`: wedge by wedge, band by band; cells without a vertex give no piece.
std::vector<ConvexPiece> wedge_pieces(const std::vector<Vec3>& vertices_B,
                                      const std::vector<std::array<int, 3>>& triangles, BodyId body,
                                      const WedgeSlicing& slicing);

/// N nearly evenly spread unit vectors (the Fibonacci, or golden-angle, spiral).
std::vector<Vec3> fibonacci_directions(int count);

}  // namespace jawsim
