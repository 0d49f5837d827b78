#include "jawsim/lattice/anchor_transport.hpp"

#include <array>

namespace jawsim {

AnchorTransport::AnchorTransport(const SkinModel& model) {
  const int n = model.node_count();
  std::vector<double> total(static_cast<std::size_t>(n), 0.0);
  for (const Anchor& an : model.anchors) total[static_cast<std::size_t>(an.node)] += an.ks;
  // Per node and body: anchors are grouped by node in no particular order, so sum into a
  // dense node x body table first (kBodyCount is 27).
  std::vector<std::array<double, kBodyCount>> per(static_cast<std::size_t>(n));
  for (auto& row : per) row.fill(0.0);
  for (const Anchor& an : model.anchors) {
    const auto i = static_cast<std::size_t>(an.node);
    if (an.body == BodyId::kWorld || !(total[i] > 0.0)) continue;
    per[i][static_cast<std::size_t>(an.body)] += an.ks / total[i];
  }
  for (int i = 0; i < n; ++i) {
    for (int b = 1; b < kBodyCount; ++b) {
      const double w = per[static_cast<std::size_t>(i)][static_cast<std::size_t>(b)];
      if (w > 0.0) shares_.push_back({i, b, w});
    }
  }
}

void AnchorTransport::apply(const AllBodyKinematics& from, const AllBodyKinematics& to,
                            double* x_W) const {
  std::array<Iso3, kBodyCount> T;
  for (int b = 0; b < kBodyCount; ++b) T[b] = to[b].X_WB * from[b].X_WB.inverse();
  // Every share reads the node's position before any of its shares moved it.
  Vec3 start = Vec3::Zero();
  std::int32_t current = -1;
  for (const Share& s : shares_) {
    Eigen::Map<Vec3> x(x_W + 3 * s.node);
    if (s.node != current) {
      current = s.node;
      start = x;
    }
    x += s.weight * (T[s.body] * start - start);
  }
}

}  // namespace jawsim
