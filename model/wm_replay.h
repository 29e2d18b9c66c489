// Uniform sequence replay for the world-model agents (spec/world-model-agents.md §1.8).
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>

namespace lidarad::model::wm {

/// Sizes of the replay buffer.
struct ReplayOptions {
  int64_t capacity = 500000;  ///< steps kept (oldest dropped first); R2-Dreamer's 5e5
  int64_t obs_dim = 259;      ///< observation length
  int64_t action_dim = 2;     ///< action (and residual) length
  uint64_t seed = 0;          ///< sampler seed
};

/// One stored step in DreamerV3's layout: the observation o_t, the reward that arrived with it,
/// its flags, and the action chosen at o_t (zeros on the last step of an episode).
struct ReplayStep {
  std::vector<float> obs;       ///< o_t, [obs_dim]
  std::vector<float> action;    ///< a_t as sampled (raw, unclipped), [action_dim]
  std::vector<float> residual;  ///< du_t of residual actors (zeros otherwise), [action_dim]
  float reward = 0.0f;          ///< r_t, the reward received on arriving at o_t (0 when is_first)
  bool is_first = false;        ///< o_t starts an episode
  bool is_last = false;         ///< o_t ends an episode (terminal or truncated)
  bool is_terminal = false;     ///< o_t ends it by termination (no bootstrap)
};

/// A batch of sequences, every tensor float32 on the requested device.
struct ReplayBatch {
  torch::Tensor obs;          ///< [B, T, obs_dim]
  torch::Tensor action;       ///< [B, T, A]
  torch::Tensor residual;     ///< [B, T, A]
  torch::Tensor reward;       ///< [B, T]
  torch::Tensor is_first;     ///< [B, T], 0/1
  torch::Tensor is_last;      ///< [B, T], 0/1
  torch::Tensor is_terminal;  ///< [B, T], 0/1
};

/// A ring buffer of steps in insertion order; sequences are windows of consecutive steps drawn
/// uniformly (they may span episode boundaries, which is_first marks).
class SequenceReplay {
 public:
  explicit SequenceReplay(const ReplayOptions& options);

  const ReplayOptions& options() const { return options_; }
  /// Steps currently stored.
  int64_t size() const { return size_; }
  /// Steps ever added.
  int64_t total_added() const { return total_added_; }

  /// Appends one step; throws std::invalid_argument on wrong sizes.
  void add(const ReplayStep& step);

  /// True when at least `length` steps are stored (one window can be sampled).
  bool can_sample(int64_t length) const { return size_ >= length; }

  /// Samples `batch` windows of `length` steps uniformly with the buffer's own RNG.
  ReplayBatch sample(int64_t batch, int64_t length, const torch::Device& device);

  /// Writes / restores contents, counters and the sampler RNG under `prefix` in an archive.
  void save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;
  void load(torch::serialize::InputArchive& archive, const std::string& prefix);

 private:
  int64_t physical(int64_t logical) const;

  ReplayOptions options_;
  std::vector<float> obs_, action_, residual_, reward_;
  std::vector<uint8_t> first_, last_, terminal_;
  int64_t size_ = 0;         ///< stored steps
  int64_t head_ = 0;         ///< physical index of the oldest step
  int64_t total_added_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace lidarad::model::wm
