// Per-entry standardisation of the flat observation for a learner's networks.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace lidarad::model {

/// x' = (x - mean) / max(std, min_std), entry by entry, with the mean and standard deviation
/// estimated (Welford, float64) from the first `freeze_after` observations it is shown and fixed
/// from then on, so that the networks see one input scale for the rest of training.
///
/// Why: MetaDrive's observation entries lie in [0, 1] but their spread differs by orders of
/// magnitude; the road-edge distances that decide whether the car leaves the road vary by ~0.03
/// between a safe and a terminal state. A world model trained on the raw values learned its
/// continue head no better than the base rate (docs/learning-runs.md, "what the world models do
/// not see"); standardised inputs make every entry's variation count alike in the encoder and in
/// the decoder's reconstruction loss. Entries that never vary (LiDAR with no traffic) get min_std,
/// so a later change of them is amplified by at most 1 / min_std.
class ObservationNormaliser {
 public:
  /// dim: observation length; freeze_after: observations that set the statistics (0 = never
  /// freeze); min_std: floor of the divisor (> 0), in observation units.
  ObservationNormaliser(int64_t dim, int64_t freeze_after, double min_std);

  /// Adds one observation ([dim]) to the statistics unless they are frozen; throws
  /// std::invalid_argument on a wrong length.
  void observe(const std::vector<float>& obs);

  /// obs [..., dim] (float) -> standardised [..., dim] on obs's device. The identity until two
  /// observations have been seen.
  torch::Tensor apply(const torch::Tensor& obs);

  int64_t count() const { return count_; }
  bool frozen() const { return freeze_after_ > 0 && count_ >= freeze_after_; }
  /// The current mean and divisor max(std, min_std), [dim] each (float64).
  std::vector<double> mean() const { return mean_; }
  std::vector<double> divisor() const;

  /// Stores / restores the statistics under `prefix` ("obs_norm/"); load throws
  /// std::runtime_error when the stored length differs from dim.
  void save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;
  void load(torch::serialize::InputArchive& archive, const std::string& prefix);

 private:
  int64_t dim_;
  int64_t freeze_after_;
  double min_std_;
  int64_t count_ = 0;
  std::vector<double> mean_, m2_;  ///< Welford's running mean and sum of squared deviations
  bool dirty_ = true;              ///< shift_ / scale_ are out of date
  torch::Tensor shift_, scale_;    ///< float32 [dim] on the device of the last apply()
};

}  // namespace lidarad::model
