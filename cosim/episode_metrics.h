// Per-episode metrics of the paper (Section IV-A2): RW, SR, RC, AS, SD, LCD, length, reason.
#pragma once

#include <string>
#include <vector>

#include "core/action.h"

namespace lidarad::cosim {

/// Why an episode ended.
enum class TerminationReason {
  kNone,          ///< still running
  kSuccess,       ///< reached the destination
  kOutOfRoad,     ///< left the road (or the reference path)
  kCrashVehicle,  ///< the ego's box overlapped another vehicle's
  kHorizon,       ///< truncated at the horizon
  kPhysicsError,  ///< the ego's state became non-finite (counted; the episode is cut)
};

std::string to_string(TerminationReason reason);

/// The metrics of one finished episode.
struct EpisodeMetrics {
  unsigned long long seed = 0;    ///< the episode (scenario) seed
  double reward = 0.0;            ///< RW: undiscounted return
  bool success = false;           ///< SR: reached the goal with no crash and no off-road
  double route_completion = 0.0;  ///< RC: fraction of the route completed at termination
  double average_speed_kmh = 0.0; ///< AS: mean speed over the steps, km/h
  double steering_delta = 0.0;    ///< SD: mean |steer_t - steer_{t-1}| of executed commands
  double acc_delta = 0.0;         ///< LCD: mean |acc_t - acc_{t-1}| of executed commands
  int length = 0;                 ///< env steps
  TerminationReason reason = TerminationReason::kNone;
};

/// Accumulates one episode's metrics step by step.
class EpisodeMetricsAccumulator {
 public:
  void reset(unsigned long long seed);
  /// One env step: executed (clipped) action, reward, ego speed (m/s).
  void add_step(const Action& executed, double reward, double speed_mps);
  /// Closes the episode.
  EpisodeMetrics finish(TerminationReason reason, double route_completion);

 private:
  EpisodeMetrics m_;
  double speed_sum_ = 0.0;
  double sd_sum_ = 0.0;
  double lcd_sum_ = 0.0;
  int deltas_ = 0;
  bool has_last_ = false;
  Action last_;
};

/// Mean and (population) standard deviation of one metric over episodes.
struct MetricSummary {
  double mean = 0.0;
  double std = 0.0;
};

/// The summary table of an evaluation: every metric as mean ± std.
struct EvaluationSummary {
  int episodes = 0;
  MetricSummary reward, success, route_completion, average_speed_kmh, steering_delta, acc_delta, length;
};

EvaluationSummary summarise(const std::vector<EpisodeMetrics>& episodes);

}  // namespace lidarad::cosim
