// LIDAR-AD on the world-model agent: the five methods of lidar_ad_methods() built from
// wm::WorldModelAgent plus the hooks below (docs/lidar-ad.md, "Agent wiring").
//
//   component            hook                       lidar-ad module
//   DLIR encoder         make_encoder               DlirWmEncoder        (e_DLIR -> posterior)
//   DLIR loss            make_representation_loss   DlirRepresentationLoss ("wm/dlir")
//   residual actor       action_parametrisation     LatentTanhResidualActions (context u_{t-1})
//   no-resact actor      action_parametrisation     DerivedResidualActions
//   E_act([a; du])       make_transition_input      ActionEmbeddingTransition
//   ARC-CL               make_extra_losses          ArcClLoss ("wm/arc")
// lidar-ad-no-dlir keeps the agent's R2-Dreamer MLP encoder and Barlow loss; lidar-ad-no-rawm-emb
// keeps its action transition input (a_t).
#pragma once

#include <memory>
#include <string>

#include "model/lidar_ad_options.h"
#include "model/wm_agent.h"
#include "model/wm_hooks.h"

namespace lidarad::model {

/// RAWM's latent-tanh residual actions: the actor sees u_{t-1} = atanh(clip(a_{t-1})), its sample
/// x, clamped to [-1, 1], becomes du = max_residual * x (so |du| <= delta while exploring too), and
/// a_t = tanh(u_{t-1} + du) (u clamped to the valid domain).
class LatentTanhResidualActions : public wm::ActionParametrisation {
 public:
  explicit LatentTanhResidualActions(const RawmOptions& options);
  std::string name() const override { return "latent-tanh-residual"; }
  int64_t context_dim(int64_t action_dim) const override { return action_dim; }
  /// u_{t-1} = atanh(clip(prev_action, -1 + eps, 1 - eps)), [N, A].
  torch::Tensor context(const torch::Tensor& prev_action) const override;
  wm::ComposedAction compose(const torch::Tensor& sample, const torch::Tensor& prev_action) const override;
  /// (atanh(clip(target)) - u_{t-1}) / delta, clamped to [-1, 1]: u moves toward the target's
  /// latent by at most delta per step, so a held target is reached in a few steps and then held
  /// (a held residual instead ramps u into saturation: docs/lidar-ad.md).
  torch::Tensor sample_toward(const torch::Tensor& target, const torch::Tensor& prev_action) const override;

 private:
  RawmOptions options_;
};

/// The no-resact ablation: absolute actions (the sample is a_t, no context) whose residual is
/// derived for E_act: du = atanh(clip(a_t)) - atanh(clip(a_{t-1})).
class DerivedResidualActions : public wm::ActionParametrisation {
 public:
  explicit DerivedResidualActions(const RawmOptions& options);
  std::string name() const override { return "absolute-derived-residual"; }
  int64_t context_dim(int64_t) const override { return 0; }
  torch::Tensor context(const torch::Tensor& prev_action) const override;
  wm::ComposedAction compose(const torch::Tensor& sample, const torch::Tensor& prev_action) const override;

 private:
  RawmOptions options_;
};

/// E_act([a_t; du_t]) as the RSSM's transition input.
class ActionEmbeddingTransition : public wm::TransitionInputModule {
 public:
  ActionEmbeddingTransition(int64_t action_dim, const RawmOptions& options);
  int64_t dim() const override { return embedding_->out_dim(); }
  torch::Tensor embed(const torch::Tensor& action, const torch::Tensor& residual) override;

 private:
  ActionEmbedding embedding_{nullptr};
};

/// The DLIR encoder as the agent's encoder: embed = e_DLIR; extras "e_risk", "gates", "risk".
class DlirWmEncoder : public wm::EncoderModule {
 public:
  /// `options` must be resolved (units > 0).
  DlirWmEncoder(const ObservationSpec& spec, const DlirOptions& options, const RiskOptions& risk);
  int64_t embed_dim() const override { return encoder_->out_dim(); }
  int64_t risk_embed_dim() const { return encoder_->risk_embed_dim(); }
  wm::EncoderOutput encode(const torch::Tensor& obs) override;
  /// The group encoders read `obs`, the risk descriptor the env's values `raw`.
  wm::EncoderOutput encode_standardised(const torch::Tensor& obs, const torch::Tensor& raw) override;

 private:
  DlirEncoder encoder_{nullptr};
};

/// The risk-weighted DLIR loss as the agent's representation loss: "wm/dlir" (scale
/// dlir.loss_scale). It needs the encoder's "e_risk" extra, so it pairs with DlirWmEncoder.
class DlirRepresentationLoss : public wm::RepresentationLossModule {
 public:
  DlirRepresentationLoss(int64_t feat_dim, int64_t embed_dim, int64_t risk_dim, const DlirOptions& options);
  std::vector<wm::LossTerm> compute(const wm::RepresentationLossInput& input) override;

 private:
  DlirLoss loss_{nullptr};
  double scale_;
};

/// ARC-CL as an extra world-model loss: "wm/arc" (scale arc.loss_scale) and the diagnostic
/// "wm/arc_accuracy" (scale 0), from the posterior sequence and the replayed transition inputs.
class ArcClLoss : public wm::WorldModelLossModule {
 public:
  explicit ArcClLoss(const ArcOptions& options);
  std::vector<wm::LossTerm> compute(const wm::WorldModelLossInput& input) override;

 private:
  ArcOptions options_;
};

/// The hooks that turn a WorldModelAgent into LIDAR-AD method `method` (one of lidar_ad_methods()).
/// Throws std::invalid_argument for an unknown method or invalid options.
wm::WorldModelHooks lidar_ad_hooks(const std::string& method, const LidarAdOptions& options);

/// Builds the agent for `method`. wm_options supplies sizes, schedule and actor-critic settings;
/// its `method` field is replaced by "r2dreamer" (LIDAR-AD has no decoder; lidar-ad-no-dlir uses
/// R2-Dreamer's Barlow loss). Agent::name() is `method`. Throws std::invalid_argument for an
/// unknown method, invalid options, or an ARC-CL horizon K >= wm_options.length.
std::unique_ptr<wm::WorldModelAgent> make_lidar_ad_agent(const std::string& method, const ObservationSpec& spec,
                                                         wm::WorldModelOptions wm_options,
                                                         const LidarAdOptions& options = {});

}  // namespace lidarad::model
