// DLIR: LIDAR-AD's decoder-free latent interaction representation (paper eqs. 14-20,
// spec/lidar-ad-method.md "DLIR encoder and loss").
//
//   e_m      = E_m(symlog x_m)               m in {ego, navigation, lidar}        (eq. 15)
//   e_risk   = E_risk(symlog g)              g from RiskDescriptor                 (eq. 15)
//   I_mn     = psi_mn(e_m (.) W_mn e_n)      all 3 unordered pairs (m before n)    (eq. 16)
//   alpha_mn = sigmoid(w_mn . [e_ego; e_nav; e_lidar; e_risk] + b_mn)              (eqs. 17-18)
//   e_DLIR   = psi_fuse([e_ego; e_nav; e_lidar; e_risk; alpha_mn I_mn ...])      (eq. 19)
//   y = P_s(feat(s_q)), v = P_e(e_DLIR), columns standardised over the N = B*T rows,
//   C = y^T v / N, omega = Norm(mean_rows softplus(W_w e_risk + b_w)) with mean(omega) = 1,
//   L_DLIR = sum_i omega_i (1 - C_ii)^2 + lambda_off sum_{i!=j} sqrt(omega_i omega_j) C_ij^2  (eq. 20)
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/observation_spec.h"
#include "model/wm_nn.h"
#include "model/lidar_ad_risk.h"

namespace lidarad::model {

/// Sizes and loss constants of DLIR. Defaults: R2-Dreamer's lambda_off 5e-4 and scale 0.05; the
/// width follows the agent's size preset (units = 0 inherits WorldModelOptions::units, as the MLP
/// encoder it replaces does); the layer counts are this project's choice ("lightweight encoders":
/// 2 layers per group instead of DreamerV3's 3 for its single encoder).
struct DlirOptions {
  int units = 0;                 ///< width of every DLIR layer and size E of e_m, e_risk, e_DLIR; 0: inherit
  int encoder_layers = 2;        ///< [Linear, RMSNorm, SiLU] layers of each E_m and of E_risk (>= 1)
  int interaction_layers = 1;    ///< layers of each psi_mn (0: psi is the identity)
  int fuse_layers = 1;           ///< layers of psi_fuse (0: e_DLIR is the concatenation itself)
  int proj_dim = 0;              ///< size D of the common space of P_s, P_e and omega; 0: the size of e_DLIR
  double lambda_off = 5e-4;      ///< off-diagonal weight lambda_off (eq. 20)
  double loss_scale = 0.05;      ///< lambda_DLIR in the world-model loss (eq. 39)
  bool detach_embedding = false; ///< true: v = P_e(sg(e_DLIR)) as R2-Dreamer does; false: both views learn
  bool detach_weights = false;   ///< true: omega is a constant to the loss (W_w, E_risk get no gradient from it)
  double std_eps = 1e-8;         ///< added to the unbiased column std in the standardisation

  /// Throws std::invalid_argument naming the first field out of range (0 is allowed for units and
  /// proj_dim; the modules themselves need resolved(), positive sizes).
  void validate() const;

  /// A copy with units = 0 replaced by `default_units` (the world model's units).
  DlirOptions resolved(int64_t default_units) const;

  /// The field list (core/options_yaml.h; YAML layout in lidar_ad_options.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("units", o.units);
    v("encoder_layers", o.encoder_layers);
    v("interaction_layers", o.interaction_layers);
    v("fuse_layers", o.fuse_layers);
    v("proj_dim", o.proj_dim);
    v("lambda_off", o.lambda_off);
    v("loss_scale", o.loss_scale);
    v("detach_embedding", o.detach_embedding);
    v("detach_weights", o.detach_weights);
    v("std_eps", o.std_eps);
  }
};

/// One gated pairwise interaction.
struct DlirInteraction {
  std::string first;     ///< group m, e.g. "ego"
  std::string second;    ///< group n, e.g. "navigation"
  torch::Tensor feature; ///< I_mn, [..., interaction_dim]
  torch::Tensor gate;    ///< alpha_mn in (0, 1), [..., 1]
};

/// Everything the DLIR encoder computes for a batch of observations [...].
struct DlirOutput {
  torch::Tensor risk;          ///< the descriptor g (constant, no gradient), [..., N_l + 6]
  torch::Tensor e_ego;         ///< [..., units]
  torch::Tensor e_nav;         ///< [..., units]
  torch::Tensor e_lidar;       ///< [..., units]
  torch::Tensor e_risk;        ///< [..., units]
  std::vector<DlirInteraction> interactions;  ///< (ego, navigation), (ego, lidar), (navigation, lidar)
  torch::Tensor gates;         ///< the three alpha_mn side by side, same order, [..., 3]
  torch::Tensor e_dlir;        ///< fused embedding, the posterior's input, [..., out_dim()]
};

/// The grouped, gated encoder. The spec must have groups "ego", "navigation" and "lidar" (the
/// risk descriptor needs their MetaDrive meaning); options.units must be > 0 (see resolved()).
class DlirEncoderImpl : public torch::nn::Module {
 public:
  DlirEncoderImpl(const ObservationSpec& spec, const DlirOptions& options, const RiskOptions& risk_options);

  /// obs [..., spec.dim()] -> DlirOutput; throws std::invalid_argument on a wrong last dim.
  /// `raw`, when given, is the same observation as the env returned it (obs standardised by the
  /// agent): the risk descriptor is computed from it, the group encoders read obs.
  DlirOutput forward(const torch::Tensor& obs, const torch::Tensor& raw = {});

  /// Size of e_DLIR (units, or the concatenation size when fuse_layers = 0).
  int64_t out_dim() const { return out_dim_; }
  /// Size of e_risk (units).
  int64_t risk_embed_dim() const { return options_.units; }
  const RiskDescriptor& risk_descriptor() const { return risk_; }

 private:
  int64_t obs_dim_;
  ObservationGroup ego_, nav_, lidar_;
  DlirOptions options_;
  RiskDescriptor risk_;
  wm::MLP enc_ego_{nullptr}, enc_nav_{nullptr}, enc_lidar_{nullptr}, enc_risk_{nullptr};
  torch::nn::ModuleList pair_proj_;  // W_mn, Linear(units -> units), no bias
  torch::nn::ModuleList pair_psi_;   // psi_mn
  torch::nn::Linear gate_{nullptr};  // all w_mn, b_mn: Linear(4 units -> 3)
  wm::MLP fuse_{nullptr};
  int64_t out_dim_ = 0;
};
TORCH_MODULE(DlirEncoder);

/// The terms of one DLIR loss evaluation (all computed on the standardised views).
struct DlirLossTerms {
  torch::Tensor loss;               ///< L_DLIR, scalar (unscaled: multiply by loss_scale in L_WM)
  torch::Tensor on_diagonal;        ///< sum_i omega_i (1 - C_ii)^2, scalar
  torch::Tensor off_diagonal;       ///< sum_{i!=j} sqrt(omega_i omega_j) C_ij^2, scalar (before lambda_off)
  torch::Tensor cross_correlation;  ///< C, [D, D]
};

/// Standardises every column of x [N, D] over its rows: (x - mean) / (unbiased std + eps).
torch::Tensor standardise_columns(const torch::Tensor& x, double eps = 1e-8);

/// Risk-weighted redundancy reduction (eq. 20). y, v: the two views [N, D] (standardised here,
/// column-wise, with standardise_columns(., eps)); omega: per-dimension weights [D].
/// With omega = 1 this is exactly R2-Dreamer's Barlow loss. Throws std::invalid_argument on
/// mismatched shapes or N < 2.
DlirLossTerms dlir_loss(const torch::Tensor& y, const torch::Tensor& v, const torch::Tensor& omega,
                        double lambda_off, double eps = 1e-8);

/// omega = Norm(mean over rows of `positive` [N, D]): the row mean divided by its own mean, so
/// mean(omega) = 1 (eq. 19's Norm). `positive` must be > 0 (softplus outputs).
torch::Tensor normalise_risk_weights(const torch::Tensor& positive);

/// What DlirLoss::forward returns.
struct DlirLossOutput {
  DlirLossTerms terms;  ///< loss and its parts
  torch::Tensor omega;  ///< weights, [D], mean 1
};

/// P_s, P_e and the weight head W_w, b_w of eq. 19-20.
class DlirLossImpl : public torch::nn::Module {
 public:
  /// feat_dim: size of feat(s_q); embed_dim: size of e_DLIR; risk_dim: size of e_risk;
  /// options.proj_dim = 0 projects onto embed_dim dimensions.
  DlirLossImpl(int64_t feat_dim, int64_t embed_dim, int64_t risk_dim, const DlirOptions& options);

  /// feat [..., feat_dim], e_dlir [..., embed_dim], e_risk [..., risk_dim] with the same leading
  /// shape (e.g. [B, T]); every leading index is one row of the N = B*T batch.
  DlirLossOutput forward(const torch::Tensor& feat, const torch::Tensor& e_dlir, const torch::Tensor& e_risk);

 private:
  DlirOptions options_;
  torch::nn::Linear proj_state_{nullptr};      // P_s, no bias
  torch::nn::Linear proj_embedding_{nullptr};  // P_e, no bias
  torch::nn::Linear weight_head_{nullptr};     // W_w, b_w
};
TORCH_MODULE(DlirLoss);

}  // namespace lidarad::model
