#include "jawsim/study/measured_run.hpp"

#include "jawsim/run/simulation.hpp"

#include <time.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

namespace jawsim {

double median(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("median of an empty list");
  std::sort(values.begin(), values.end());
  const std::size_t mid = values.size() / 2;
  return values.size() % 2 == 1 ? values[mid] : 0.5 * (values[mid - 1] + values[mid]);
}

namespace {

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// simulate(), turning "this backend cannot run here" into a status for the Bullet skin
// only: for our own lattice an exception is a bug and must propagate.
bool try_simulate(const Scene& scene, FrameSink* sink, SimulationResult& result,
                  std::string& why_not) {
  if (scene.skin_backend != SkinBackend::kBullet) {
    result = simulate(scene, sink);
    return true;
  }
  try {
    result = simulate(scene, sink);
    return true;
  } catch (const std::exception& e) {
    why_not = e.what();
    return false;
  }
}

}  // namespace

MeasuredRun measure_run(const Scene& scene, int repeats, bool record, double repeat_budget_s) {
  MeasuredRun run;
  std::vector<double> walls, cpus;
  double total_s = 0.0;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    // The next repeat is expected to take as long as the last one.
    if (r > 0 && total_s + walls.back() > repeat_budget_s) break;
    TrajectoryRecorder recorder;
    SimulationResult result;
    std::string why_not;
    const double cpu_start = thread_cpu_s();
    if (!try_simulate(scene, record && r == 0 ? &recorder : nullptr, result, why_not)) {
      run.status = kStatusUnavailable;
      run.reason = why_not;
      return run;
    }
    walls.push_back(result.wall_time_s);
    cpus.push_back(thread_cpu_s() - cpu_start);
    total_s += result.wall_time_s;
    if (r == 0) {
      run.force_evals = result.stats.force_evals;
      run.steps = result.stats.steps_accepted + result.stats.steps_rejected;
      run.newton_iterations = result.stats.newton_iterations;
      run.linear_solves = result.stats.linear_solves;
      run.factorizations = result.stats.factorizations;
      run.sim_time_s = result.sim_time_s;
      if (!result.outcome.ok()) {
        run.status = kStatusDiverged;
        run.reason = result.outcome.reason;
        break;  // a failed run's cost is what it took to fail; no repeats
      }
      if (record) run.trajectory = recorder.take();
    }
  }
  run.repeats = static_cast<int>(walls.size());
  run.wall_s = median(walls);
  run.cpu_s = median(cpus);
  return run;
}

}  // namespace jawsim
