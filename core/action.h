// The ego action shared by the environment, the rule-based driver and every agent.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace lidarad {

/// One control command, in the paper's order [acc, steer], each in [-1, 1].
///
/// acc >= 0 is throttle (fraction of the maximum engine force), acc < 0 is brake (fraction of the
/// maximum brake force). steer > 0 turns left (fraction of the maximum wheel angle, 40 deg for the
/// default car). Values outside [-1, 1] are clipped by the environment; non-finite values are an
/// error (see check_finite).
struct Action {
  double acc = 0.0;    ///< throttle (+) / brake (-), normalised, [-1, 1]
  double steer = 0.0;  ///< steering, left positive, normalised, [-1, 1]

  static constexpr int kDim = 2;  ///< number of action components

  /// The action as an array in the canonical order [acc, steer].
  std::array<double, kDim> as_array() const { return {acc, steer}; }

  /// Builds an action from an array in the canonical order [acc, steer].
  static Action from_array(const std::array<double, kDim>& a) { return Action{a[0], a[1]}; }

  /// True when both components are finite.
  bool is_finite() const { return std::isfinite(acc) && std::isfinite(steer); }

  /// Throws std::invalid_argument naming `where` if a component is NaN or infinite.
  void check_finite(const std::string& where) const {
    if (!is_finite()) {
      throw std::invalid_argument(where + ": non-finite action [acc=" + std::to_string(acc) +
                                  ", steer=" + std::to_string(steer) +
                                  "]; actions must be finite numbers in [-1, 1]");
    }
  }
};

/// Action bounds: every component lies in [low, high] (both [-1, 1] for this task).
struct ActionBounds {
  double low = -1.0;   ///< lower bound of every action component
  double high = 1.0;   ///< upper bound of every action component
};

}  // namespace lidarad
