#include "jawsim/study/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace jawsim {

void TrajectoryRecorder::on_frame(int frame, const SkinState& state) {
  if (frame != trajectory_.frames()) {
    throw std::logic_error("TrajectoryRecorder: frame " + std::to_string(frame) +
                           " arrived out of order");
  }
  trajectory_.x_W.push_back(state.x_W);
}

TrajectoryError trajectory_error(const Trajectory& run, const Trajectory& reference) {
  if (run.frames() != reference.frames()) {
    throw std::invalid_argument("trajectory_error: " + std::to_string(run.frames()) +
                                " frames against " + std::to_string(reference.frames()));
  }
  TrajectoryError e;
  double sum_sq = 0.0;
  long long samples = 0;
  for (int k = 1; k < run.frames(); ++k) {
    const Eigen::VectorXd& x = run.x_W[k];
    const Eigen::VectorXd& x_ref = reference.x_W[k];
    if (x.size() != x_ref.size())
      throw std::invalid_argument("trajectory_error: node counts differ");
    for (Eigen::Index i = 0; i + 2 < x.size(); i += 3) {
      const double d2 = (x.segment<3>(i) - x_ref.segment<3>(i)).squaredNorm();
      sum_sq += d2;
      e.max_m = std::max(e.max_m, std::sqrt(d2));
      ++samples;
    }
    ++e.frames;
  }
  e.rms_m = samples > 0 ? std::sqrt(sum_sq / static_cast<double>(samples)) : 0.0;
  return e;
}

}  // namespace jawsim
