#pragma once
/// \file convex_support_map.hpp
/// The support map of a convex polytope by hill climbing on its edge graph: the rig's
/// tooth hulls answer Bullet's GJK and EPA queries through it.
///
/// GJK asks a shape for its support point s(d) = argmax_i d . p_i tens of times per
/// pair of touching teeth and step; a scan over every hull vertex made that 87 % of
/// the narrow phase and about half of chew.json's rig (perf, Bullet's
/// btConvexHullShape). On a convex polytope a vertex that no neighbour beats along d
/// is a maximum over the whole polytope (the edge directions at a vertex generate its
/// tangent cone, so if any point were higher some edge would rise), so steepest ascent
/// along the edges from any start finds the scan's maximum. The start comes from a
/// table over the cube's faces (kCells x kCells cells on each, the best vertex for the
/// direction through each cell's centre, found by a scan when the map is built): the
/// climb from there is a move or two, whatever the last query asked (one tooth answers
/// several pairs in turn), and the answer depends on d alone.

#include "jawsim/mesh/triangle_mesh.hpp"  // Vec3

#include <utility>
#include <vector>

namespace jawsim {

/// The vertices of a convex polytope and the neighbours of each (its edge graph).
class ConvexSupportMap {
 public:
  /// `p` the polytope's vertices (every one extreme), `edges` its edges as vertex index
  /// pairs, each once in either direction. Throws std::invalid_argument on an index out
  /// of range or a vertex with no edge (the climb could not leave it).
  ConvexSupportMap(std::vector<Vec3> p, const std::vector<std::pair<int, int>>& edges);

  /// Index of a vertex maximising d . p, by steepest ascent from `start`: the same
  /// maximum value as scan(d) (a tie may pick another vertex of equal value).
  int climb(const Vec3& d, int start) const;
  /// Index of the first vertex maximising d . p, by a scan of all (the reference).
  int scan(const Vec3& d) const;
  /// climb(d, start) from the table's vertex for d's cell: the support query.
  int support(const Vec3& d) const { return climb(d, start_[static_cast<std::size_t>(cell(d))]); }

  /// Cells along each edge of a cube face in the start table.
  static constexpr int kCells = 6;

  const std::vector<Vec3>& vertices() const { return p_; }
  int vertex_count() const { return static_cast<int>(p_.size()); }

 private:
  /// The cube-map cell d points through: face 2 a + (d_a < 0) for the axis a of d's
  /// largest component, then the other two components over |d_a| in kCells bins.
  static int cell(const Vec3& d);

  /// A neighbour of a vertex with its position copied beside its index, so a climb
  /// step reads one contiguous run of memory instead of gathering p_ through indices
  /// (the same products in the same order: the same answers, bit for bit).
  struct Neighbour {
    Vec3 p;
    int index;
  };

  std::vector<Vec3> p_;
  std::vector<int> start_;  // best vertex per cell, 6 kCells^2
  std::vector<int> first_;  // neighbours of i: neighbours_[first_[i] .. first_[i + 1])
  std::vector<Neighbour> neighbours_;
};

/// The convex hull of `points` shrunk by `shrink` (in their unit; never by more than a
/// quarter of the hull's inner radius), by Bullet's btConvexHullComputer, as the rig
/// builds each tooth's collision hull. `shrunk` receives the shrink taken (negative
/// when the computer failed). Throws std::runtime_error when the hull has no volume.
ConvexSupportMap shrunk_convex_hull(const std::vector<Vec3>& points, double shrink,
                                    double* shrunk = nullptr);

}  // namespace jawsim
