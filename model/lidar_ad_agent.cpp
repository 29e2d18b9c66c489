#include "model/lidar_ad_agent.h"

#include <stdexcept>

namespace lidarad::model {
namespace {

// the states at times [t0, t0 + len) of a sequence [B, T, ...], flattened b-major to [B * len, ...]
wm::RssmState slice_time(const wm::RssmState& s, int64_t t0, int64_t len) {
  auto cut = [&](const torch::Tensor& x) { return x.slice(1, t0, t0 + len).flatten(0, 1); };
  return {cut(s.deter), cut(s.stoch), cut(s.logits)};
}

}  // namespace

LatentTanhResidualActions::LatentTanhResidualActions(const RawmOptions& options) : options_(options) {
  options_.validate();
}

torch::Tensor LatentTanhResidualActions::context(const torch::Tensor& prev_action) const {
  return rawm_inverse_action(prev_action, options_.eps);
}

wm::ComposedAction LatentTanhResidualActions::compose(const torch::Tensor& sample,
                                                      const torch::Tensor& prev_action) const {
  // Prop. 2's bound |du| <= delta (spec: "bounded residual head"): the sample of the head, mean in
  // (-1, 1) plus Gaussian noise, is clamped to [-1, 1] before it is scaled by delta, so the explored
  // residual is bounded like the mode. The clamp passes its gradient as rawm_advance's clamp of u
  // does (options_.clamp_gradient), so the pathwise actor gradient still reaches a sample outside
  // the bound.
  const auto bounded = rawm_clamp(sample, -1.0, 1.0, options_.clamp_gradient);
  const auto du = options_.max_residual * bounded;
  const auto u_prev = context(prev_action);
  const auto step = rawm_advance(u_prev, du, options_.eps, options_.clamp_gradient);
  if (options_.transition_residual == TransitionResidual::kApplied) return {step.a, step.u - u_prev};
  return {step.a, du};
}

torch::Tensor LatentTanhResidualActions::sample_toward(const torch::Tensor& target,
                                                      const torch::Tensor& prev_action) const {
  const auto gap = rawm_inverse_action(target, options_.eps) - context(prev_action);
  return (gap / options_.max_residual).clamp(-1.0, 1.0);
}

DerivedResidualActions::DerivedResidualActions(const RawmOptions& options) : options_(options) {
  options_.validate();
}

torch::Tensor DerivedResidualActions::context(const torch::Tensor& prev_action) const {
  return prev_action.narrow(-1, 0, 0);
}

wm::ComposedAction DerivedResidualActions::compose(const torch::Tensor& sample,
                                                   const torch::Tensor& prev_action) const {
  return {sample, rawm_derived_residual(sample, prev_action, options_.eps)};
}

ActionEmbeddingTransition::ActionEmbeddingTransition(int64_t action_dim, const RawmOptions& options) {
  embedding_ = register_module("embedding", ActionEmbedding(action_dim, options));
}

torch::Tensor ActionEmbeddingTransition::embed(const torch::Tensor& action, const torch::Tensor& residual) {
  return embedding_->forward(action, residual);
}

DlirWmEncoder::DlirWmEncoder(const ObservationSpec& spec, const DlirOptions& options, const RiskOptions& risk) {
  encoder_ = register_module("dlir", DlirEncoder(spec, options, risk));
}

wm::EncoderOutput DlirWmEncoder::encode(const torch::Tensor& obs) { return encode_standardised(obs, {}); }

wm::EncoderOutput DlirWmEncoder::encode_standardised(const torch::Tensor& obs, const torch::Tensor& raw) {
  const auto out = encoder_->forward(obs, raw);
  wm::EncoderOutput result;
  result.embed = out.e_dlir;
  result.extras["e_risk"] = out.e_risk;
  result.extras["gates"] = out.gates;
  result.extras["risk"] = out.risk;
  return result;
}

DlirRepresentationLoss::DlirRepresentationLoss(int64_t feat_dim, int64_t embed_dim, int64_t risk_dim,
                                               const DlirOptions& options)
    : scale_(options.loss_scale) {
  loss_ = register_module("dlir_loss", DlirLoss(feat_dim, embed_dim, risk_dim, options));
}

std::vector<wm::LossTerm> DlirRepresentationLoss::compute(const wm::RepresentationLossInput& input) {
  if (!input.encoder || !input.encoder->extras.count("e_risk")) {
    throw std::invalid_argument("DlirRepresentationLoss: the encoder output has no 'e_risk' (use DlirWmEncoder)");
  }
  const auto out = loss_->forward(input.post_feat, input.encoder->embed, input.encoder->extras.at("e_risk"));
  return {{"wm/dlir", out.terms.loss, scale_}};
}

ArcClLoss::ArcClLoss(const ArcOptions& options) : options_(options) { options_.validate(); }

std::vector<wm::LossTerm> ArcClLoss::compute(const wm::WorldModelLossInput& input) {
  if (!input.states || !input.rssm) {
    throw std::invalid_argument("ArcClLoss: the input needs the posterior states and the RSSM");
  }
  const std::shared_ptr<wm::RssmImpl> rssm = input.rssm;
  const bool sample = options_.sample_prior;
  ArcRssm<wm::RssmState> iface;
  iface.prior_step = [rssm, sample](const wm::RssmState& s, const torch::Tensor& d) {
    return rssm->imagine_step(s, d, sample);
  };
  iface.feature = [rssm](const wm::RssmState& s) { return rssm->feat(s); };
  iface.time_slice = slice_time;
  iface.select_rows = [](const wm::RssmState& s, const torch::Tensor& index) { return s.select(index); };
  const auto out = arc_cl_loss(input.states->post, input.transition_inputs, input.is_first, iface, options_);
  return {{"wm/arc", out.loss, options_.loss_scale}, {"wm/arc_accuracy", out.accuracy, 0.0}};
}

wm::WorldModelHooks lidar_ad_hooks(const std::string& method, const LidarAdOptions& options) {
  const LidarAdMethod& m = lidar_ad_method(method);
  options.validate();
  const LidarAdComponents c = m.components;
  wm::WorldModelHooks hooks;
  hooks.name = m.name;
  hooks.options_yaml = lidar_ad_options_to_yaml_string(options);
  hooks.canonical_options_yaml = [](const std::string& text) {
    return lidar_ad_options_to_yaml_string(lidar_ad_options_from_yaml_string(text));
  };
  if (c.representation == RepresentationKind::kDlir) {
    const auto dlir = options.dlir;
    const auto risk = options.risk;
    hooks.make_encoder = [dlir, risk](const wm::HookContext& ctx) -> std::shared_ptr<wm::EncoderModule> {
      return std::make_shared<DlirWmEncoder>(*ctx.spec, dlir.resolved(ctx.options->units), risk);
    };
    hooks.make_representation_loss =
        [dlir](const wm::HookContext& ctx) -> std::shared_ptr<wm::RepresentationLossModule> {
      const auto resolved = dlir.resolved(ctx.options->units);
      // e_risk has `units` entries, like every DLIR embedding
      return std::make_shared<DlirRepresentationLoss>(ctx.feat_dim, ctx.embed_dim, resolved.units, resolved);
    };
  }
  if (c.action == ActionParametrisation::kResidual) {
    hooks.action_parametrisation = std::make_shared<LatentTanhResidualActions>(options.rawm);
  } else {
    hooks.action_parametrisation = std::make_shared<DerivedResidualActions>(options.rawm);
  }
  if (c.transition_input == TransitionInputKind::kActionEmbedding) {
    const auto rawm = options.rawm;
    hooks.make_transition_input = [rawm](const wm::HookContext& ctx) -> std::shared_ptr<wm::TransitionInputModule> {
      return std::make_shared<ActionEmbeddingTransition>(ctx.action_dim, rawm);
    };
  }
  if (c.arc) {
    const auto arc = options.arc;
    hooks.make_extra_losses.push_back(
        [arc](const wm::HookContext&) -> std::shared_ptr<wm::WorldModelLossModule> {
          return std::make_shared<ArcClLoss>(arc);
        });
  }
  return hooks;
}

std::unique_ptr<wm::WorldModelAgent> make_lidar_ad_agent(const std::string& method, const ObservationSpec& spec,
                                                         wm::WorldModelOptions wm_options,
                                                         const LidarAdOptions& options) {
  auto hooks = lidar_ad_hooks(method, options);
  if (lidar_ad_method(method).components.arc && options.arc.horizon >= wm_options.length) {
    throw std::invalid_argument("make_lidar_ad_agent: the ARC-CL horizon K = " + std::to_string(options.arc.horizon) +
                                " must be below the replayed sequence length T = " +
                                std::to_string(wm_options.length));
  }
  wm_options.method = "r2dreamer";
  return std::make_unique<wm::WorldModelAgent>(spec, wm_options, std::move(hooks));
}

}  // namespace lidarad::model
