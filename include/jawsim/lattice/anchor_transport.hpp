#pragma once
/// \file anchor_transport.hpp
/// Carries skin nodes along with the bodies their anchors hang on: the starting guess of
/// the static Newton solve at a new pose.
///
/// A node tied only to the mandible moves, when the mandible moves rigidly by
/// T = X_WM(to) X_WM(from)^-1, to T x (exactly, at equilibrium, if its neighbours do the
/// same). A node tied to several bodies (the parting band's blend frames, the skull and
/// the mandible) is moved by the blend of their motions weighted by its anchor stiffness
/// on each, k_B / sum k:
///   x' = x + sum_B (k_B / sum k) (T_B x - x).
/// Anchors on the world contribute nothing (T = I). Between two of eat.json's frames the
/// open jaw carries the chin by millimetres: starting Newton from the carried skin leaves
/// it only the band's own deformation to find.

#include "jawsim/lattice/body.hpp"
#include "jawsim/lattice/skin_model.hpp"

#include <cstdint>
#include <vector>

namespace jawsim {

class AnchorTransport {
 public:
  /// The nodes' stiffness shares per moving body (allocates, once).
  explicit AnchorTransport(const SkinModel& model);
  /// Moves x_W (3 n, world frame, m) from the bodies' poses `from` to `to`. No allocation.
  void apply(const AllBodyKinematics& from, const AllBodyKinematics& to, double* x_W) const;
  /// Entries (node, body) with a non-zero share.
  std::size_t share_count() const { return shares_.size(); }

 private:
  struct Share {
    std::int32_t node;
    int body;       // BodyId value, never the world
    double weight;  // k_B / sum k over the node's anchors, in (0, 1]
  };
  std::vector<Share> shares_;
};

}  // namespace jawsim
