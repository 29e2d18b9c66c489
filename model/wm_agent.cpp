#include "model/wm_agent.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>

#include "core/options_yaml.h"
#include "model/checkpoint.h"
#include "model/model_free_util.h"
#include "model/saliency.h"

namespace lidarad::model::wm {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<torch::Tensor> params_of(const torch::nn::Module& m) { return m.parameters(true); }

void append(std::vector<torch::Tensor>* out, const std::vector<torch::Tensor>& more) {
  out->insert(out->end(), more.begin(), more.end());
}

torch::Device resolve_device(const std::string& name) {
  if (name == "cuda") {
    if (!torch::cuda::is_available()) {
      throw std::invalid_argument("WorldModelAgent: device 'cuda' requested but this LibTorch has no usable CUDA device");
    }
    return torch::Device(torch::kCUDA);
  }
  return torch::Device(torch::kCPU);
}

// builds the default modules of the method where no hook is given
std::shared_ptr<RepresentationLossModule> default_representation(const WorldModelOptions& o, const HookContext& ctx) {
  if (o.method == "dreamerv3") {
    return std::make_shared<DecoderLoss>(ctx.feat_dim, ctx.spec->dim(), o.units, o.decoder_layers, o.scale_rec);
  }
  return std::make_shared<BarlowLoss>(ctx.feat_dim, ctx.embed_dim, o.barlow_lambda, o.scale_barlow);
}

// the replay's sizes: latents for the replay context, the online window of length + context steps
ReplayOptions replay_options(const WorldModelOptions& o, const ObservationSpec& spec) {
  ReplayOptions r;
  r.capacity = o.replay_capacity;
  r.obs_dim = spec.dim();
  r.action_dim = spec.action_dim;
  r.seed = o.seed;
  if (o.replay_context > 0) {
    r.latent_deter = o.deter;
    r.latent_stoch = o.stoch;
    r.latent_classes = o.classes;
  }
  r.online_window = o.replay_online ? o.length + o.replay_context : 0;
  r.terminal_share = o.replay_terminal_share;
  return r;
}

}  // namespace

HorizonSurvival horizon_survival(const torch::Tensor& imagined_cont, const torch::Tensor& is_terminal,
                                 const torch::Tensor& is_last, double gamma) {
  torch::NoGradGuard no_grad;
  using torch::indexing::Slice;
  const int64_t h_len = imagined_cont.size(0), b = is_terminal.size(0), t_len = is_terminal.size(1);
  HorizonSurvival out;
  if (t_len - h_len < 1) return out;
  const int64_t starts = t_len - h_len;  // t = 0 .. T - H - 1
  const auto first = Slice(0, starts);
  // imagined: the product of the per-step continue probabilities (the head predicts gamma * P)
  const auto alive_im =
      (imagined_cont / gamma).clamp_max(1.0).prod(0).reshape({b, t_len}).index({Slice(), first});  // [B, T-H]
  auto terminal_ahead = torch::zeros({b, starts}, is_terminal.options());
  auto truncated_ahead = torch::zeros({b, starts}, is_terminal.options());
  const auto truncation = is_last * (1.0 - is_terminal);  // [B, T]
  for (int64_t j = 1; j <= h_len; ++j) {
    const auto ahead = Slice(j, j + starts);
    terminal_ahead = torch::maximum(terminal_ahead, is_terminal.index({Slice(), ahead}));
    truncated_ahead = torch::maximum(truncated_ahead, truncation.index({Slice(), ahead}));
  }
  const auto counted = (1.0 - is_last.index({Slice(), first})) * (1.0 - truncated_ahead);  // [B, T-H]
  out.starts = static_cast<int64_t>(counted.sum().item<double>());
  if (out.starts == 0) return out;
  out.imagined = (alive_im * counted).sum().item<double>() / static_cast<double>(out.starts);
  out.replayed = ((1.0 - terminal_ahead) * counted).sum().item<double>() / static_cast<double>(out.starts);
  return out;
}

torch::Tensor lambda_returns(const torch::Tensor& reward, const torch::Tensor& cont, const torch::Tensor& value,
                             double lambda) {
  const int64_t h_len = reward.size(0);
  std::vector<torch::Tensor> ret(static_cast<size_t>(h_len));
  auto next = value[h_len];
  for (int64_t k = h_len - 1; k >= 0; --k) {
    next = reward[k] + cont[k + 1] * ((1.0 - lambda) * value[k + 1] + lambda * next);
    ret[static_cast<size_t>(k)] = next;
  }
  return torch::stack(ret, 0);
}

WorldModelAgent::WorldModelAgent(const ObservationSpec& spec, const WorldModelOptions& options, WorldModelHooks hooks)
    : spec_(spec),
      options_(options),
      hooks_(std::move(hooks)),
      device_(resolve_device(options.device)),
      replay_(replay_options(options, spec)),
      retnorm_(options.retnorm_rate),
      gen_(at::make_generator<at::CPUGeneratorImpl>(options.seed)) {
  options_.validate();
  if (spec.dim() <= 0 || spec.action_dim <= 0) {
    throw std::invalid_argument("WorldModelAgent: the observation spec needs groups and action_dim > 0");
  }
  if (options_.obs_norm) {
    obs_norm_ = std::make_unique<ObservationNormaliser>(spec.dim(), options_.obs_norm_steps, options_.obs_norm_min_std);
  }
  GeneratorScope own_stream(gen_);
  // CUDA draws use the device's generators, which have no such scope: seeded here (process-wide)
  if (device_.is_cuda()) torch::cuda::manual_seed_all(options_.seed);
  const auto& o = options_;
  const int64_t a_dim = spec.action_dim;

  // build the modules in dependency order: encoder, transition input, RSSM, losses, heads
  nets_ = WorldModelNets();
  HookContext ctx;
  ctx.spec = &spec_;
  ctx.options = &options_;
  ctx.action_dim = a_dim;
  auto& n = *nets_;
  n.encoder = hooks_.make_encoder ? hooks_.make_encoder(ctx)
                                  : std::make_shared<MlpEncoder>(spec.dim(), o.units, o.encoder_layers);
  if (!n.encoder) throw std::invalid_argument("WorldModelAgent: make_encoder returned null");
  n.register_module("encoder", n.encoder);
  ctx.embed_dim = n.encoder->embed_dim();
  n.transition = hooks_.make_transition_input ? hooks_.make_transition_input(ctx)
                                              : std::make_shared<ActionTransitionInput>(a_dim);
  if (!n.transition) throw std::invalid_argument("WorldModelAgent: make_transition_input returned null");
  n.register_module("transition", n.transition);
  ctx.transition_dim = n.transition->dim();

  RssmOptions ro;
  ro.deter = o.deter;
  ro.hidden = o.hidden;
  ro.stoch = o.stoch;
  ro.classes = o.classes;
  ro.blocks = o.blocks;
  ro.embed_dim = ctx.embed_dim;
  ro.transition_dim = ctx.transition_dim;
  ro.unimix = o.unimix;
  n.rssm = n.register_module("rssm", Rssm(ro));
  ctx.feat_dim = ro.feat_dim();

  n.representation =
      hooks_.make_representation_loss ? hooks_.make_representation_loss(ctx) : default_representation(o, ctx);
  if (n.representation) n.register_module("representation", n.representation);
  for (size_t i = 0; i < hooks_.make_extra_losses.size(); ++i) {
    auto m = hooks_.make_extra_losses[i](ctx);
    if (!m) throw std::invalid_argument("WorldModelAgent: an extra-loss factory returned null");
    n.extra_losses.push_back(n.register_module("extra_loss" + std::to_string(i), m));
  }

  action_param_ = hooks_.action_parametrisation ? hooks_.action_parametrisation : std::make_shared<AbsoluteActions>();
  const int64_t actor_in = ctx.feat_dim + action_param_->context_dim(a_dim);
  const int64_t bins = twohot_.num_bins();
  n.reward = n.register_module("reward", MlpHead(ctx.feat_dim, o.units, o.reward_layers, bins, 0.0));
  n.cont = n.register_module("cont", MlpHead(ctx.feat_dim, o.units, o.continue_layers, 1, 1.0));
  n.actor = n.register_module("actor", MlpHead(actor_in, o.units, o.actor_layers, 2 * a_dim, 0.01));
  const int64_t critic_in = o.critic_context ? actor_in : ctx.feat_dim;
  n.critic = n.register_module("critic", MlpHead(critic_in, o.units, o.critic_layers, bins, 0.0));
  slow_critic_ = MlpHead(critic_in, o.units, o.critic_layers, bins, 0.0);

  if (o.actor_average_rate > 0.0) {
    // its initial weights are copied from the actor below: the draws of building it are undone,
    // so that every later draw (sampling, replay) is the same as without an averaged actor
    auto def = at::detail::getDefaultCPUGenerator();
    const auto state = def.get_state();
    averaged_actor_ = MlpHead(actor_in, o.units, o.actor_layers, 2 * a_dim, 0.01);
    def.set_state(state);
  }

  nets_->to(device_);
  slow_critic_->to(device_);
  {
    torch::NoGradGuard no_grad;
    auto copy_frozen = [](const torch::nn::Module& from, torch::nn::Module& to) {
      const auto src = from.parameters();
      auto dst = to.parameters();
      for (size_t i = 0; i < src.size(); ++i) dst[i].copy_(src[i]);
      for (auto& p : dst) p.requires_grad_(false);
    };
    copy_frozen(*nets_->critic, *slow_critic_);
    if (averaged_actor_) {
      averaged_actor_->to(device_);
      copy_frozen(*nets_->actor, *averaged_actor_);
    }
  }

  // one optimiser over every trainable module, as in current DreamerV3
  auto params = world_model_parameters();
  std::vector<double> lr_scales(params.size(), 1.0);
  const auto actor = actor_parameters(), critic = critic_parameters();
  append(&params, actor);
  lr_scales.resize(params.size(), o.optimizer.actor_lr_scale);
  append(&params, critic);
  lr_scales.resize(params.size(), o.optimizer.critic_lr_scale);
  optimizer_ = std::make_unique<WorldModelOptimizer>(params, o.optimizer, lr_scales);
  begin_episode();
}

std::string WorldModelAgent::name() const { return hooks_.name.empty() ? options_.method : hooks_.name; }

std::vector<torch::Tensor> WorldModelAgent::world_model_parameters() const {
  const auto& n = *nets_;
  std::vector<torch::Tensor> p;
  append(&p, params_of(*n.encoder));
  append(&p, params_of(*n.transition));
  append(&p, params_of(*n.rssm));
  if (n.representation) append(&p, params_of(*n.representation));
  for (const auto& m : n.extra_losses) append(&p, params_of(*m));
  append(&p, params_of(*n.reward));
  append(&p, params_of(*n.cont));
  return p;
}

std::vector<torch::Tensor> WorldModelAgent::actor_parameters() const { return params_of(*nets_->actor); }

std::vector<torch::Tensor> WorldModelAgent::critic_parameters() const { return params_of(*nets_->critic); }

torch::Tensor WorldModelAgent::critic_input(const torch::Tensor& feat, const torch::Tensor& prev_action) const {
  if (!options_.critic_context) return feat;
  return policy_input(feat, prev_action);
}

torch::Tensor WorldModelAgent::policy_input(const torch::Tensor& feat, const torch::Tensor& prev_action) const {
  if (action_param_->context_dim(spec_.action_dim) == 0) return feat;
  return torch::cat({feat, action_param_->context(prev_action)}, -1);
}

BoundedNormal WorldModelAgent::policy(const torch::Tensor& input, bool averaged) {
  auto& head = averaged && averaged_actor_ ? averaged_actor_ : nets_->actor;
  return BoundedNormal::from_head(head(input), options_.actor_min_std, options_.actor_max_std);
}

// ---- acting ---------------------------------------------------------------------------------

void WorldModelAgent::begin_episode() {
  policy_state_ = nets_->rssm->initial(1, device_);
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(device_);
  prev_input_ = torch::zeros({1, nets_->transition->dim()}, opts);
  prev_action_ = torch::zeros({1, spec_.action_dim}, opts);
  policy_first_ = true;
  replay_in_episode_ = false;
  hold_left_ = 0;
}

ActOutput WorldModelAgent::act(const std::vector<float>& obs, bool explore) {
  if (static_cast<int>(obs.size()) != spec_.dim()) {
    throw std::invalid_argument("WorldModelAgent::act: expected an observation of " + std::to_string(spec_.dim()) +
                                " values, got " + std::to_string(obs.size()));
  }
  torch::NoGradGuard no_grad;
  GeneratorScope own_stream(gen_);
  const auto x = torch::from_blob(const_cast<float*>(obs.data()), {1, spec_.dim()}, torch::kFloat32).clone().to(device_);
  const auto first = torch::full({1}, policy_first_ ? 1.0f : 0.0f, x.options());
  if (policy_first_) prev_action_.zero_();
  const auto enc = obs_norm_ ? nets_->encoder->encode_standardised(obs_norm_->apply(x), x) : nets_->encoder->encode(x);
  auto post = nets_->rssm->post_step(policy_state_, prev_input_, enc.embed, first, explore);
  const auto feat = nets_->rssm->feat(post);
  const auto dist = policy(policy_input(feat, prev_action_), acting_averaged_);
  auto sample = explore ? dist.sample() : dist.mode();
  if (explore && policy_steps_ < options_.explore_hold_steps) {
    if (hold_left_ <= 0) {
      hold_sample_ = torch::rand_like(sample) * 2.0 - 1.0;
      hold_left_ = options_.explore_hold_length;
    }
    --hold_left_;
    sample = action_param_->sample_toward(hold_sample_, prev_action_);
  }
  auto composed = action_param_->compose(sample, prev_action_);
  auto a_cpu = composed.action.to(torch::kCPU, torch::kFloat64);
  auto r_cpu = composed.residual.to(torch::kCPU, torch::kFloat64);
  if (!torch::isfinite(a_cpu).all().item<bool>() || !torch::isfinite(r_cpu).all().item<bool>()) {
    // guard (spec §5 pitfall 3): never hand a NaN to the env or the RSSM
    ++num_nonfinite_actions_;
    composed.action = torch::zeros_like(composed.action);
    composed.residual = torch::zeros_like(composed.residual);
    a_cpu.zero_();
    r_cpu.zero_();
  }
  prev_input_ = nets_->transition->embed(composed.action, composed.residual);
  prev_action_ = composed.action;
  policy_state_ = post;
  policy_first_ = false;

  ActOutput out;
  const double lo = spec_.action_bounds.low, hi = spec_.action_bounds.high;
  const auto* pa = a_cpu.data_ptr<double>();
  const auto* pr = r_cpu.data_ptr<double>();
  for (int i = 0; i < Action::kDim && i < spec_.action_dim; ++i) {
    out.raw[i] = pa[i];
    out.residual[i] = pr[i];
  }
  out.action = Action{std::clamp(out.raw[0], lo, hi), std::clamp(out.raw[1], lo, hi)};
  return out;
}

ActDiagnosis WorldModelAgent::diagnose(const std::vector<float>& obs) {
  if (static_cast<int>(obs.size()) != spec_.dim()) {
    throw std::invalid_argument("WorldModelAgent::diagnose: expected an observation of " +
                                std::to_string(spec_.dim()) + " values, got " + std::to_string(obs.size()));
  }
  // act(obs, false) step by step, with gradients on and nothing stored: the mode draws no randomness
  torch::AutoGradMode grad_on(true);
  const auto x = torch::from_blob(const_cast<float*>(obs.data()), {1, spec_.dim()}, torch::kFloat32)
                     .clone()
                     .to(device_)
                     .requires_grad_(true);
  const auto first = torch::full({1}, policy_first_ ? 1.0f : 0.0f, x.options().requires_grad(false));
  const auto prev_action = policy_first_ ? torch::zeros_like(prev_action_) : prev_action_;
  const auto enc = obs_norm_ ? nets_->encoder->encode_standardised(obs_norm_->apply(x), x) : nets_->encoder->encode(x);
  const auto post = nets_->rssm->post_step(policy_state_, prev_input_, enc.embed, first, /*sample=*/false);
  const auto dist = policy(policy_input(nets_->rssm->feat(post), prev_action), acting_averaged_);
  const auto action = action_param_->compose(dist.mode(), prev_action).action;  // [1, A]

  ActDiagnosis out;
  out.saliency = action_saliency(action, x);
  const auto h = post.deter.detach().to(torch::kCPU, torch::kFloat32).reshape({-1}).contiguous();
  out.latent.assign(h.data_ptr<float>(), h.data_ptr<float>() + h.numel());
  return out;
}

// ---- replay ---------------------------------------------------------------------------------

void WorldModelAgent::add_replay_step(const std::vector<float>& obs, const ActOutput* act, float reward, bool first,
                                      bool last, bool terminal) {
  ReplayStep s;
  s.obs = obs;
  s.action.assign(static_cast<size_t>(spec_.action_dim), 0.0f);
  s.residual.assign(static_cast<size_t>(spec_.action_dim), 0.0f);
  if (act) {
    for (int i = 0; i < spec_.action_dim && i < Action::kDim; ++i) {
      s.action[i] = static_cast<float>(act->raw[i]);
      s.residual[i] = static_cast<float>(act->residual[i]);
    }
  }
  s.reward = reward;
  s.is_first = first;
  s.is_last = last;
  s.is_terminal = terminal;
  if (act && options_.replay_context > 0 && policy_state_.deter.defined()) {
    // the posterior act() computed for this observation: the replay context of the next window
    const auto d = policy_state_.deter.detach().to(torch::kCPU, torch::kFloat32).reshape({-1}).contiguous();
    const auto z = policy_state_.stoch.detach().to(torch::kCPU).reshape({options_.stoch, -1}).argmax(-1).to(torch::kUInt8);
    s.deter.assign(d.data_ptr<float>(), d.data_ptr<float>() + d.numel());
    s.stoch.assign(z.data_ptr<uint8_t>(), z.data_ptr<uint8_t>() + z.numel());
  }
  replay_.add(s);
}

void WorldModelAgent::observe(const Transition& tr) {
  const bool first = !replay_in_episode_;
  if (obs_norm_) obs_norm_->observe(tr.obs);
  add_replay_step(tr.obs, &tr.act, first ? 0.0f : replay_pending_reward_, first, false, false);
  replay_in_episode_ = true;
  replay_pending_reward_ = static_cast<float>(tr.reward);
  if (tr.terminated || tr.truncated) {
    // the final observation closes the episode in DreamerV3's layout
    add_replay_step(tr.next_obs, nullptr, replay_pending_reward_, false, true, tr.terminated);
    replay_in_episode_ = false;
  }
  ++policy_steps_;
  ++pending_steps_;
}

// ---- training -------------------------------------------------------------------------------

WorldModelLosses WorldModelAgent::compute_losses(const ReplayBatch& batch) {
  const auto& o = options_;
  auto& n = *nets_;
  auto& rssm = n.rssm;
  const int64_t b = batch.obs.size(0), t_len = batch.obs.size(1), a_dim = spec_.action_dim;
  const int64_t num = b * t_len;
  WorldModelLosses out;
  auto metric = [&out](const std::string& name, const torch::Tensor& v) {
    out.metrics.push_back({name, v.detach().item<double>()});
  };

  // world model: encoder, posterior pass, KL, reward, continue, representation, extras
  auto t0 = Clock::now();
  // the networks' view of the observations (standardised with obs_norm) and the env's values
  const auto obs_raw = batch.obs.reshape({num, -1});
  const auto obs_flat = obs_norm_ ? obs_norm_->apply(obs_raw) : obs_raw;
  const auto enc = obs_norm_ ? n.encoder->encode_standardised(obs_flat, obs_raw) : n.encoder->encode(obs_flat);
  const auto embed = enc.embed.reshape({b, t_len, -1});
  const auto trans = n.transition->embed(batch.action.reshape({num, a_dim}), batch.residual.reshape({num, a_dim}))
                         .reshape({b, t_len, -1});
  // the start of every sequence: the stored context latent and the input of the true previous
  // action (replay context), or the zero state with a zero input
  auto start = rssm->initial(b, batch.obs.device());
  torch::Tensor first_input;
  const bool with_context = batch.start_deter.defined();
  if (with_context) {
    const auto valid = batch.start_valid.unsqueeze(-1);
    start.deter = batch.start_deter * valid;
    start.stoch = batch.start_stoch * valid.unsqueeze(-1);
    first_input = n.transition->embed(batch.prev_action, batch.prev_residual) * valid;
  }
  const auto states = rssm->observe(embed, shift_transition_inputs(trans, first_input), batch.is_first, start, true);
  out.posterior = states.post.detach();
  const auto post_feat = rssm->feat(states.post);  // [B, T, F]
  const auto dyn = free_bits(categorical_kl(states.post.logits.detach(), states.prior.logits), o.free_nats).mean();
  const auto rep = free_bits(categorical_kl(states.post.logits, states.prior.logits.detach()), o.free_nats).mean();
  // per-row reward and continue losses [B, T]; terminal rows weighted by terminal_weight
  const auto row_weight = 1.0 + (o.terminal_weight - 1.0) * batch.is_terminal;
  const auto reward_logits = n.reward(post_feat);       // [B, T, bins]
  const auto cont_logit = n.cont(post_feat).squeeze(-1);  // [B, T]
  const auto rew = (twohot_.loss(reward_logits, batch.reward) * row_weight).mean();
  const auto con_target = (1.0 - batch.is_terminal) * o.gamma;
  const auto con = (-Bernoulli{cont_logit}.log_prob(con_target) * row_weight).mean();
  auto wm = o.scale_dyn * dyn + o.scale_rep * rep + o.scale_rew * rew + o.scale_con * con;
  metric("wm/dyn", dyn);
  metric("wm/rep", rep);
  metric("wm/reward", rew);
  metric("wm/continue", con);
  // what the heads believe on the batch's terminal rows (crash, out of road, success): the rows the
  // agent must foresee to slow down, about 1 in 100 of the data. Logged only for batches that hold
  // one, so the training log's mean is over terminal rows, not diluted by batches without any.
  {
    torch::NoGradGuard no_grad;
    const auto terminal = batch.is_terminal > 0.5;  // [B, T] bool
    const int64_t n_terminal = terminal.sum().item<int64_t>();
    if (n_terminal > 0) {
      const auto predicted = twohot_.mean(reward_logits).masked_select(terminal);
      const auto target = batch.reward.masked_select(terminal);
      metric("wm/terminal_reward_abs_err", (predicted - target).abs().mean());
      metric("wm/terminal_reward_pred", predicted.mean());
      metric("wm/terminal_p_cont", Bernoulli{cont_logit}.prob().masked_select(terminal).mean());
      metric("wm/terminal_rows", torch::tensor(static_cast<double>(n_terminal)));
    }
  }
  const auto post_feat_flat = post_feat.reshape({num, -1});
  if (n.representation) {
    for (const auto& term : n.representation->compute({post_feat_flat, &enc, obs_flat})) {
      wm = wm + term.scale * term.value;
      metric(term.name, term.value);
    }
  }
  for (const auto& extra : n.extra_losses) {
    for (const auto& term : extra->compute({&states, trans, batch.is_first, &enc, rssm.ptr()})) {
      wm = wm + term.scale * term.value;
      metric(term.name, term.value);
    }
  }
  timings_.world_model_forward = seconds_since(t0);

  // imagination from every posterior state of the sequences the actor and critic learn from. With
  // REINFORCE nothing of the rollout needs a graph but the actor's outputs; with the pathwise
  // ("dynamics") gradient the whole rollout keeps its graph so that the lambda-return can be
  // differentiated into the action samples.
  t0 = Clock::now();
  const int64_t h_len = o.horizon;
  const bool pathwise = o.actor_grad == "dynamics";
  // the actor runs once per imagined step with its graph kept, so the actor loss below reuses these
  // outputs instead of a second actor pass over all H*N states
  std::vector<torch::Tensor> feats, means, stds, samples, prev_actions;
  // a_{t-1} at each replayed step: the previous replayed action, zero at an episode start, [B, T, A]
  const auto replay_prev_action =
      shift_transition_inputs(batch.action, with_context ? batch.prev_action : torch::Tensor()) *
      (1.0 - batch.is_first).unsqueeze(-1);
  // those sequences: all, or (replay_terminal_share_actor false) the ones the terminal share did
  // not draw; `ac_rows` selects them along the batch dimension
  torch::Tensor keep;  // [B'] int64; undefined = all B
  if (!o.replay_terminal_share_actor && batch.terminal_drawn.defined()) {
    const auto drawn = batch.terminal_drawn > 0.5;
    if (drawn.any().item<bool>()) keep = torch::nonzero(drawn.logical_not()).squeeze(-1);
  }
  const auto ac_rows = [&keep](const torch::Tensor& x) { return keep.defined() ? x.index_select(0, keep) : x; };
  const auto post_ac = keep.defined() ? states.post.select(keep) : states.post;  // [B', T, ...]
  const auto prev_action_ac = ac_rows(replay_prev_action);                         // [B', T, A]
  const auto is_terminal_ac = ac_rows(batch.is_terminal), is_last_ac = ac_rows(batch.is_last);  // [B', T]
  const auto reward_ac = ac_rows(batch.reward);                                    // [B', T]
  const int64_t b_ac = post_ac.deter.size(0), num_ac = b_ac * t_len;  // B', N' = B' * T
  {
    torch::AutoGradMode rollout_grad(pathwise);
    auto state = post_ac.flatten_time().detach();
    auto prev_action = prev_action_ac.reshape({num_ac, a_dim});
    feats.push_back(rssm->feat(state));
    prev_actions.push_back(prev_action);
    for (int64_t k = 0; k < h_len; ++k) {
      BoundedNormal step_dist;
      {
        torch::AutoGradMode with_grad(true);
        step_dist = policy(policy_input(feats.back(), prev_action));
      }
      // REINFORCE scores a stop-gradiented sample; the pathwise gradient needs the reparameterised one
      const auto x = pathwise ? step_dist.sample() : BoundedNormal{step_dist.mean.detach(), step_dist.std.detach()}.sample();
      const auto composed = action_param_->compose(x, prev_action);
      state = rssm->imagine_step(state, n.transition->embed(composed.action, composed.residual), true);
      means.push_back(step_dist.mean);
      stds.push_back(step_dist.std);
      samples.push_back(x);
      feats.push_back(rssm->feat(state));
      prev_action = composed.action;
      prev_actions.push_back(prev_action);
    }
  }
  const auto feat_seq = torch::stack(feats, 0);  // [H+1, N', F]; a graph only with the pathwise gradient
  const auto prev_action_seq = torch::stack(prev_actions, 0);  // a_{t-1} of each state, [H+1, N', A]
  const auto critic_in = critic_input(feat_seq, prev_action_seq);  // [H+1, N', F (+ context)]
  timings_.imagination = seconds_since(t0);

  // returns, actor, critic and replay value losses
  t0 = Clock::now();
  using torch::indexing::Slice;
  torch::Tensor rew_im, con_im, v_slow, v_slow_rep;
  // with its gradient: the replay value loss also trains the world model through the posterior
  const auto rep_critic_in = critic_input(ac_rows(post_feat), prev_action_ac);  // [B', T, F (+ context)]
  {
    torch::NoGradGuard no_grad;
    const auto tail = feat_seq.index({Slice(1, torch::indexing::None)});
    rew_im = twohot_.mean(n.reward(tail));                                     // [H, N']
    const auto con_start = ((1.0 - is_terminal_ac.reshape({1, num_ac})) * o.gamma);
    con_im = torch::cat({con_start, torch::sigmoid(n.cont(tail).squeeze(-1))}, 0);  // [H+1, N']
    v_slow = twohot_.mean(slow_critic_(critic_in.index({Slice(0, h_len)})));   // [H, N']
    v_slow_rep = twohot_.mean(slow_critic_(rep_critic_in));                    // [B', T]
  }
  const auto critic_logits = n.critic(critic_in.detach());  // [H+1, N', K]
  const auto value = twohot_.mean(critic_logits).detach();  // [H+1, N']
  const auto returns = lambda_returns(rew_im, con_im, value, o.lambda);            // [H, N'], no gradient
  const auto weight = torch::cumprod(con_im, 0).index({Slice(0, h_len)}).detach();  // [H, N']
  if (torch::isfinite(returns).all().item<bool>()) retnorm_.update(returns);
  {
    const auto survival = horizon_survival(con_im.index({Slice(1, torch::indexing::None)}).detach(), is_terminal_ac,
                                           is_last_ac, o.gamma);
    if (survival.starts > 0) {
      out.metrics.push_back({"imagine/alive_h", survival.imagined});
      out.metrics.push_back({"replay/alive_h", survival.replayed});
    }
  }
  const BoundedNormal dist{torch::stack(means, 0), torch::stack(stds, 0)};  // [H, N', A]
  const auto ent = dist.entropy();
  torch::Tensor actor_loss;
  if (pathwise) {
    // the same lambda-return with its graph: rewards and values of the imagined states carry the
    // gradient back through the RSSM steps into the reparameterised samples (continuation weights
    // stay constants, as in DreamerV3-2023's backprop actor)
    const auto rew_grad = twohot_.mean(n.reward(feat_seq.index({Slice(1, torch::indexing::None)})));
    const auto value_grad = twohot_.mean(n.critic(critic_in));
    const auto returns_grad = lambda_returns(rew_grad, con_im, value_grad, o.lambda);
    const auto adv = (returns_grad - value.index({Slice(0, h_len)})) / retnorm_.scale();
    actor_loss = (-weight * (adv + o.entropy * ent)).mean();
  } else {
    const auto adv = ((returns - value.index({Slice(0, h_len)})) / retnorm_.scale()).detach();
    const auto logp = dist.log_prob(torch::stack(samples, 0));
    actor_loss = (-weight * (logp * adv + o.entropy * ent)).mean();
  }
  // CAPS's temporal term (action_change_penalty): how far the mode of each imagined step's head
  // moves the command from the executed a_{t-1} (a constant), squared and summed over A, [H, N'].
  // Logged either way; it joins the actor loss (with a graph into the actor) only when enabled.
  torch::Tensor action_change;
  {
    torch::AutoGradMode penalty_grad(o.action_change_penalty > 0.0);
    const auto executed = prev_action_seq.index({Slice(0, h_len)}).detach();  // [H, N', A]
    action_change = (action_param_->compose(dist.mean, executed).action - executed).pow(2).sum(-1);
  }
  if (o.action_change_penalty > 0.0) {
    actor_loss = actor_loss + o.action_change_penalty * (weight * action_change).mean();
  }
  const auto logits_h = critic_logits.index({Slice(0, h_len)});
  const auto critic_loss =
      (weight * (twohot_.loss(logits_h, returns) + o.slowreg * twohot_.loss(logits_h, v_slow))).mean();

  // replay value loss: lambda-return on the real sequence bootstrapped with the imagined R_0
  const auto boot = returns[0].reshape({b_ac, t_len}).detach();
  std::vector<torch::Tensor> rep_ret(static_cast<size_t>(t_len - 1));
  {
    torch::NoGradGuard no_grad;
    auto next = boot.select(1, t_len - 1);
    for (int64_t k = t_len - 2; k >= 0; --k) {
      const auto live = (1.0 - is_terminal_ac.select(1, k + 1)) * o.gamma;
      const auto cont = (1.0 - is_last_ac.select(1, k + 1)) * o.lambda;
      next = reward_ac.select(1, k + 1) + live * ((1.0 - cont) * boot.select(1, k + 1) + cont * next);
      rep_ret[static_cast<size_t>(k)] = next;
    }
  }
  const auto rep_returns = torch::stack(rep_ret, 1);                                     // [B', T-1]
  const auto rep_weight = (1.0 - is_last_ac.index({Slice(), Slice(0, t_len - 1)}));      // [B', T-1]
  const auto rep_logits = n.critic(rep_critic_in.index({Slice(), Slice(0, t_len - 1)}));  // [B', T-1, K]
  const auto repval_loss =
      (rep_weight * (twohot_.loss(rep_logits, rep_returns) +
                     o.slowreg * twohot_.loss(rep_logits, v_slow_rep.index({Slice(), Slice(0, t_len - 1)}))))
          .mean();
  timings_.actor_critic = seconds_since(t0);

  out.world_model = wm;
  out.actor = o.scale_policy * actor_loss;
  out.critic = o.scale_value * critic_loss;
  out.repval = o.scale_repval * repval_loss;
  out.total = out.world_model + out.actor + out.critic + out.repval;
  metric("wm/loss", wm);
  metric("actor/loss", actor_loss);
  metric("actor/entropy", ent.mean());
  metric("actor/action_change", action_change.mean());
  metric("critic/loss", critic_loss);
  metric("critic/repval", repval_loss);
  metric("critic/value_mean", value.mean());
  metric("returns/mean", returns.mean());
  out.metrics.push_back({"returns/lo", retnorm_.lo()});
  out.metrics.push_back({"returns/hi", retnorm_.hi()});
  return out;
}

namespace {

// dst <- (1 - rate) dst + rate src, parameter by parameter (two heads of one shape)
void move_average(const torch::nn::Module& src_module, torch::nn::Module& dst_module, double rate) {
  torch::NoGradGuard no_grad;
  const auto src = src_module.parameters();
  auto dst = dst_module.parameters();
  for (size_t i = 0; i < src.size(); ++i) dst[i].mul_(1.0 - rate).add_(src[i], rate);
}

}  // namespace

void WorldModelAgent::update_slow_critic() { move_average(*nets_->critic, *slow_critic_, options_.slow_rate); }

void WorldModelAgent::update_averaged_actor() {
  move_average(*nets_->actor, *averaged_actor_, options_.actor_average_rate);
}

bool WorldModelAgent::train_step(const ReplayBatch& batch, std::vector<UpdateDatum>* metrics) {
  GeneratorScope own_stream(gen_);

  nets_->train();
  optimizer_->zero_grad();
  auto losses = compute_losses(batch);
  if (!std::isfinite(losses.total.item<double>())) {
    ++num_skipped_;
    return false;
  }
  auto t0 = Clock::now();
  if (options_.actor_grad == "dynamics") {
    // the pathwise actor loss reaches the world model and critic through the imagined rollout:
    // take its gradient for the actor's parameters only, then backpropagate everything else
    const auto actor_params = actor_parameters();
    const auto actor_grads = torch::autograd::grad({losses.actor}, actor_params, {}, false, false, true);
    (losses.world_model + losses.critic + losses.repval).backward();
    for (size_t i = 0; i < actor_params.size(); ++i) {
      if (!actor_grads[i].defined()) continue;
      auto& g = actor_params[i].mutable_grad();
      g = g.defined() ? g + actor_grads[i] : actor_grads[i];
    }
  } else {
    losses.total.backward();
  }
  timings_.backward = seconds_since(t0);
  // a non-finite gradient anywhere skips the whole update
  double sq = 0.0;
  for (const auto& p : nets_->parameters()) {
    if (p.grad().defined()) sq += p.grad().pow(2).sum().item<double>();
  }
  if (!std::isfinite(sq)) {
    optimizer_->zero_grad();
    ++num_skipped_;
    return false;
  }
  if (options_.replay_context > 0 && batch.slot.defined() && batch.start_deter.defined()) {
    replay_.update_latents(batch.slot, losses.posterior.deter, losses.posterior.stoch);
  }
  t0 = Clock::now();
  optimizer_->step();
  ++num_updates_;
  if (num_updates_ % options_.slow_every == 0) update_slow_critic();
  if (averaged_actor_) update_averaged_actor();
  timings_.optimizer = seconds_since(t0);
  if (metrics) {
    *metrics = std::move(losses.metrics);
    metrics->push_back({"opt/grad_norm", std::sqrt(sq)});
    metrics->push_back({"opt/lr", optimizer_->current_lr()});
  }
  return true;
}

UpdateResult WorldModelAgent::update() {
  UpdateResult result;
  const int64_t bt = options_.batch * options_.length;
  if (replay_.size() < std::max(bt, options_.length + options_.replay_context)) {
    // training starts once the replay holds B*T steps (and one window); no credit is banked before that
    pending_steps_ = 0;
    return result;
  }
  credit_ += static_cast<double>(pending_steps_) * options_.train_ratio / static_cast<double>(bt);
  pending_steps_ = 0;
  const auto due = static_cast<int64_t>(std::floor(credit_));
  credit_ -= static_cast<double>(due);
  std::map<std::string, std::pair<double, int>> sums;
  std::vector<std::string> order;
  for (int64_t i = 0; i < due; ++i) {
    auto batch = replay_.sample(options_.batch, options_.length, device_, options_.replay_context);
    std::vector<UpdateDatum> m;
    if (!train_step(batch, &m)) {
      ++result.num_skipped_nonfinite;
      continue;
    }
    ++result.num_updates;
    for (const auto& d : m) {
      if (!sums.count(d.name)) order.push_back(d.name);
      sums[d.name].first += d.value;
      sums[d.name].second += 1;
    }
  }
  for (const auto& name : order) result.metrics.push_back({name, sums[name].first / sums[name].second});
  if (result.num_updates + result.num_skipped_nonfinite > 0) {
    result.metrics.push_back({"train/updates_total", static_cast<double>(num_updates_)});
    result.metrics.push_back({"train/skipped_total", static_cast<double>(num_skipped_)});
    result.metrics.push_back({"act/nonfinite_total", static_cast<double>(num_nonfinite_actions_)});
  }
  return result;
}

// ---- checkpoints ----------------------------------------------------------------------------

std::string WorldModelAgent::checkpoint_config() const {
  std::string cfg = options_.to_yaml() + "\nagent_name: " + name() + "\n";
  // one YAML map: the options' keys, agent_name and the hooks' own top-level keys
  if (!hooks_.options_yaml.empty()) cfg += "# hook options\n" + hooks_.options_yaml;
  return cfg;
}

namespace {

// A checkpoint_config() text as its three parts, each in a canonical form: the options as
// WorldModelOptions reads and writes them again (so the text of an older binary, with doubles in
// 17 digits or legacy keys, compares by value), the agent name, and the hooks' keys as YAML.
struct CheckpointConfig {
  std::string options, name, hooks;
  bool operator==(const CheckpointConfig& o) const { return options == o.options && name == o.name && hooks == o.hooks; }
};

CheckpointConfig parse_checkpoint_config(const std::string& text,
                                         const std::function<std::string(const std::string&)>& canonical_hooks) {
  const YAML::Node all = YAML::Load(text);
  const auto keys = option_keys<WorldModelOptions>();
  YAML::Node wm(YAML::NodeType::Map), hooks(YAML::NodeType::Map);
  CheckpointConfig c;
  for (const auto& kv : all) {
    const auto key = kv.first.as<std::string>();
    if (key == "agent_name") {
      c.name = kv.second.as<std::string>();
    } else if (std::find(keys.begin(), keys.end(), key) != keys.end() || key == "flush_denormal" ||
               key == "tune_malloc") {
      wm[key] = kv.second;
    } else {
      hooks[key] = kv.second;
    }
  }
  c.options = WorldModelOptions::from_yaml(wm).to_yaml();
  c.hooks = YAML::Dump(hooks);
  if (canonical_hooks && hooks.size() > 0) c.hooks = canonical_hooks(c.hooks);
  return c;
}

}  // namespace

void WorldModelAgent::save(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  torch::serialize::OutputArchive a;
  {
    const auto cfg = checkpoint_config();
    auto t = torch::empty({static_cast<int64_t>(cfg.size())}, torch::kUInt8);
    std::memcpy(t.data_ptr(), cfg.data(), cfg.size());
    a.write("config", t);
  }
  torch::serialize::OutputArchive nets_a, slow_a;
  nets_->save(nets_a);
  slow_critic_->save(slow_a);
  a.write("nets", nets_a);
  a.write("slow_critic", slow_a);
  if (averaged_actor_) {
    torch::serialize::OutputArchive avg_a;
    averaged_actor_->save(avg_a);
    a.write("averaged_actor", avg_a);
  }
  optimizer_->save(a, "opt/");
  retnorm_.save(a, "retnorm/");
  if (obs_norm_) obs_norm_->save(a, "obs_norm/");
  write_generator(a, "torch_rng", gen_);
  write_counter(a, "num_updates", num_updates_);
  write_counter(a, "num_skipped", num_skipped_);
  write_counter(a, "policy_steps", policy_steps_);
  write_counter(a, "pending_steps", pending_steps_);
  write_counter(a, "nonfinite_actions", num_nonfinite_actions_);
  a.write("credit", torch::tensor({credit_}, torch::kFloat64));
  a.write("policy/deter", policy_state_.deter.cpu());
  a.write("policy/stoch", policy_state_.stoch.cpu());
  a.write("policy/logits", policy_state_.logits.cpu());
  a.write("policy/prev_input", prev_input_.cpu());
  a.write("policy/prev_action", prev_action_.cpu());
  write_counter(a, "policy/first", policy_first_ ? 1 : 0);
  write_counter(a, "replay/in_episode", replay_in_episode_ ? 1 : 0);
  a.write("replay/pending_reward", torch::tensor({static_cast<double>(replay_pending_reward_)}, torch::kFloat64));
  save_archive_atomically(a, dir + "/agent.pt");
  torch::serialize::OutputArchive r;
  replay_.save(r, "replay/");
  save_archive_atomically(r, dir + "/replay.pt");
}

void WorldModelAgent::load(const std::string& dir) {
  torch::serialize::InputArchive a;
  load_archive(a, dir + "/agent.pt");
  try {
    torch::Tensor cfg_t;
    a.read("config", cfg_t);
    const std::string cfg(reinterpret_cast<const char*>(cfg_t.data_ptr()), static_cast<size_t>(cfg_t.numel()));
    bool same = false;
    try {
      const auto& canon = hooks_.canonical_options_yaml;
      same = parse_checkpoint_config(cfg, canon) == parse_checkpoint_config(checkpoint_config(), canon);
    } catch (const std::exception&) {
      same = false;  // a stored config this binary cannot read is not this agent's
    }
    if (!same) {
      throw std::runtime_error("WorldModelAgent::load: " + dir +
                               "/agent.pt was written by an agent with different options, hook options or name");
    }
    torch::serialize::InputArchive nets_a, slow_a;
    a.read("nets", nets_a);
    a.read("slow_critic", slow_a);
    load_module_checked(*nets_, nets_a, dir + "/agent.pt: nets");
    load_module_checked(*slow_critic_, slow_a, dir + "/agent.pt: slow_critic");
    nets_->to(device_);
    slow_critic_->to(device_);
    if (averaged_actor_) {
      torch::serialize::InputArchive avg_a;
      a.read("averaged_actor", avg_a);
      load_module_checked(*averaged_actor_, avg_a, dir + "/agent.pt: averaged_actor");
      averaged_actor_->to(device_);
    }
    optimizer_->load(a, "opt/");
    retnorm_.load(a, "retnorm/");
    if (obs_norm_) obs_norm_->load(a, "obs_norm/");
    read_generator(a, "torch_rng", gen_);
    num_updates_ = read_counter(a, "num_updates");
    num_skipped_ = read_counter(a, "num_skipped");
    policy_steps_ = read_counter(a, "policy_steps");
    pending_steps_ = read_counter(a, "pending_steps");
    num_nonfinite_actions_ = read_counter(a, "nonfinite_actions");
    // a fresh tensor per key: InputArchive::read assigns into a defined tensor in place
    auto read = [&a](const std::string& key) {
      torch::Tensor x;
      a.read(key, x);
      return x;
    };
    credit_ = read("credit").item<double>();
    policy_state_.deter = read("policy/deter").to(device_);
    policy_state_.stoch = read("policy/stoch").to(device_);
    policy_state_.logits = read("policy/logits").to(device_);
    prev_input_ = read("policy/prev_input").to(device_);
    prev_action_ = read("policy/prev_action").to(device_);
    policy_first_ = read_counter(a, "policy/first") != 0;
    replay_in_episode_ = read_counter(a, "replay/in_episode") != 0;
    replay_pending_reward_ = static_cast<float>(read("replay/pending_reward").item<double>());
  } catch (const c10::Error& e) {
    throw std::runtime_error("WorldModelAgent::load: corrupt checkpoint " + dir + "/agent.pt: " +
                             e.what_without_backtrace());
  }
  torch::serialize::InputArchive r;
  load_archive(r, dir + "/replay.pt");
  try {
    replay_.load(r, "replay/");
  } catch (const c10::Error& e) {
    throw std::runtime_error("WorldModelAgent::load: corrupt replay " + dir + "/replay.pt: " + e.what_without_backtrace());
  }
}

}  // namespace lidarad::model::wm
