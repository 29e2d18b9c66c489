#include "cosim/episode_metrics.h"

#include <cmath>

namespace lidarad::cosim {

std::string to_string(TerminationReason reason) {
  switch (reason) {
    case TerminationReason::kNone: return "none";
    case TerminationReason::kSuccess: return "success";
    case TerminationReason::kOutOfRoad: return "out_of_road";
    case TerminationReason::kCrashVehicle: return "crash_vehicle";
    case TerminationReason::kHorizon: return "horizon";
    case TerminationReason::kPhysicsError: return "physics_error";
  }
  return "unknown";
}

void EpisodeMetricsAccumulator::reset(unsigned long long seed) {
  m_ = EpisodeMetrics{};
  m_.seed = seed;
  speed_sum_ = sd_sum_ = lcd_sum_ = 0.0;
  deltas_ = 0;
  has_last_ = false;
}

void EpisodeMetricsAccumulator::add_step(const Action& a, double reward, double speed_mps) {
  m_.reward += reward;
  ++m_.length;
  speed_sum_ += speed_mps * 3.6;
  if (has_last_) {
    sd_sum_ += std::abs(a.steer - last_.steer);
    lcd_sum_ += std::abs(a.acc - last_.acc);
    ++deltas_;
  }
  last_ = a;
  has_last_ = true;
}

EpisodeMetrics EpisodeMetricsAccumulator::finish(TerminationReason reason, double route_completion) {
  m_.reason = reason;
  m_.success = reason == TerminationReason::kSuccess;
  m_.route_completion = route_completion;
  m_.average_speed_kmh = m_.length > 0 ? speed_sum_ / m_.length : 0.0;
  m_.steering_delta = deltas_ > 0 ? sd_sum_ / deltas_ : 0.0;
  m_.acc_delta = deltas_ > 0 ? lcd_sum_ / deltas_ : 0.0;
  return m_;
}

EvaluationSummary summarise(const std::vector<EpisodeMetrics>& eps) {
  EvaluationSummary s;
  s.episodes = static_cast<int>(eps.size());
  auto stat = [&](auto getter) {
    MetricSummary m;
    if (eps.empty()) return m;
    for (const auto& e : eps) m.mean += getter(e);
    m.mean /= static_cast<double>(eps.size());
    for (const auto& e : eps) m.std += (getter(e) - m.mean) * (getter(e) - m.mean);
    m.std = std::sqrt(m.std / static_cast<double>(eps.size()));
    return m;
  };
  s.reward = stat([](const EpisodeMetrics& e) { return e.reward; });
  s.success = stat([](const EpisodeMetrics& e) { return e.success ? 1.0 : 0.0; });
  s.route_completion = stat([](const EpisodeMetrics& e) { return e.route_completion; });
  s.average_speed_kmh = stat([](const EpisodeMetrics& e) { return e.average_speed_kmh; });
  s.steering_delta = stat([](const EpisodeMetrics& e) { return e.steering_delta; });
  s.acc_delta = stat([](const EpisodeMetrics& e) { return e.acc_delta; });
  s.length = stat([](const EpisodeMetrics& e) { return static_cast<double>(e.length); });
  return s;
}

}  // namespace lidarad::cosim
