// Uniform sequence replay for the world-model agents (spec/world-model-agents.md §1.8).
#pragma once

#include <cstdint>
#include <deque>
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
  /// Stored RSSM latent per step, for the replay context (0 = none): the GRU state size D and
  /// the categorical latent shape S x C (stored as S class indices).
  int64_t latent_deter = 0, latent_stoch = 0, latent_classes = 0;
  /// DreamerV3's online queue: every `online_window` added steps the window of the newest
  /// `online_window` steps is queued, and sample() takes queued windows (oldest first) before it
  /// draws uniformly, so every new step is trained on soon after it arrives. 0 = off. The agent
  /// sets it to length + context.
  int64_t online_window = 0;
  /// Not DreamerV3's (0 = DreamerV3's uniform sampling): the share of each batch's rows, in [0, 1),
  /// drawn as windows that end on a stored terminal step (crash, out of road, success), chosen
  /// uniformly among the stored terminal steps that have a full window before them; the other rows
  /// are sampled as before. round(share * batch) rows per batch (drawn with replacement), after any
  /// online windows; none while no stored terminal step has a full window before it. A terminal is
  /// about one step in 100 on the driving task.
  double terminal_share = 0.0;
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
  /// The posterior latent at o_t (replay context); empty = none yet (a zero state is used).
  std::vector<float> deter;       ///< h_t, [latent_deter]
  std::vector<uint8_t> stoch;     ///< class index of each latent of z_t, [latent_stoch]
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
  /// Replay context (sample() with context = 1; undefined otherwise): the step before the window.
  torch::Tensor start_deter;     ///< its stored h, [B, D] (zeros where none is stored)
  torch::Tensor start_stoch;     ///< its stored z as one-hot, [B, S, C]
  torch::Tensor start_valid;     ///< 1 where a latent was stored for it, [B]
  torch::Tensor prev_action;     ///< its action a_{-1}, [B, A] (the true previous action)
  torch::Tensor prev_residual;   ///< its residual du_{-1}, [B, A]
  torch::Tensor slot;            ///< buffer slot of every window step, [B, T] int64 (CPU), for update_latents
  /// 1 for the windows drawn by the terminal share (ReplayOptions::terminal_share), 0 for the
  /// online and uniform ones, [B] float32 on the batch's device.
  torch::Tensor terminal_drawn;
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

  /// Samples `batch` windows of `length` steps with the buffer's own RNG: queued online windows
  /// first (when options.online_window > 0), then round(terminal_share * batch) windows ending on
  /// a terminal step (when options.terminal_share > 0), then uniformly. With `context` = 1 each window is
  /// preceded by one context step whose stored latent and action fill the batch's start_* and
  /// prev_* fields (DreamerV3's replay context); online windows then span context + length steps.
  ReplayBatch sample(int64_t batch, int64_t length, const torch::Device& device, int64_t context = 0);

  /// Writes posterior latents back to the slots of a sampled batch (DreamerV3 refreshes the stored
  /// context latents after every training pass): deter [B, T, D], stoch one-hot [B, T, S, C].
  void update_latents(const torch::Tensor& slot, const torch::Tensor& deter, const torch::Tensor& stoch);

  /// Terminal steps stored (those terminal_share draws from, if a full window precedes them).
  int64_t terminal_count() const { return static_cast<int64_t>(terminal_ids_.size()); }

  /// Windows waiting in the online queue.
  int64_t online_pending() const { return static_cast<int64_t>(online_queue_.size()); }

  /// Writes / restores contents, counters and the sampler RNG under `prefix` in an archive.
  void save(torch::serialize::OutputArchive& archive, const std::string& prefix) const;
  void load(torch::serialize::InputArchive& archive, const std::string& prefix);

 private:
  int64_t physical(int64_t logical) const;
  /// Rebuilds terminal_ids_ from the stored flags (after load).
  void index_terminals();

  ReplayOptions options_;
  std::vector<float> obs_, action_, residual_, reward_;
  std::vector<uint8_t> first_, last_, terminal_;
  std::vector<float> deter_;           ///< [capacity * latent_deter]
  std::vector<uint8_t> stoch_;         ///< [capacity * latent_stoch]
  std::vector<uint8_t> latent_valid_;  ///< 1 where a latent is stored
  std::deque<int64_t> online_queue_;   ///< window starts as counts of steps ever added (total_added ids)
  std::deque<int64_t> terminal_ids_;   ///< stored terminal steps, oldest first, as total_added ids
  int64_t size_ = 0;         ///< stored steps
  int64_t head_ = 0;         ///< physical index of the oldest step
  int64_t total_added_ = 0;
  std::mt19937_64 rng_;
};

}  // namespace lidarad::model::wm
