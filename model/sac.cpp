#include "model/sac.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>

#include "model/checkpoint.h"
#include "model/fused_adam.h"
#include "model/saliency.h"

namespace lidarad::model {

namespace {

constexpr double kLog2 = 0.69314718055994530942;
constexpr double kHalfLog2Pi = 0.91893853320467274178;

torch::Tensor to_batch(const std::vector<float>& values, int64_t rows, int64_t cols, const torch::Device& device) {
  return torch::from_blob(const_cast<float*>(values.data()), {rows, cols}, torch::kFloat32).clone().to(device);
}

}  // namespace

void SacOptions::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("SacOptions: " + what); };
  if (hidden_sizes.empty()) fail("hidden_sizes must list at least one layer");
  for (auto h : hidden_sizes)
    if (h <= 0) fail("hidden_sizes must be positive");
  parse_mlp_activation(activation);
  try {
    parse_compute_dtype(compute_dtype);
  } catch (const std::invalid_argument& e) {
    fail(std::string("compute_dtype: ") + e.what());
  }
  if (!(actor_lr > 0) || !(critic_lr > 0) || !(alpha_lr > 0)) fail("learning rates must be > 0");
  if (batch_size <= 0) fail("batch_size must be > 0");
  if (!(gamma >= 0 && gamma <= 1)) fail("gamma must lie in [0, 1]");
  if (!(tau > 0 && tau <= 1)) fail("tau must lie in (0, 1]");
  if (replay_capacity < batch_size) fail("replay_capacity must be >= batch_size");
  if (warmup_steps < 0) fail("warmup_steps must be >= 0");
  if (updates_per_step < 0) fail("updates_per_step must be >= 0");
  if (n_step < 1) fail("n_step must be >= 1");
  if (!(init_alpha > 0) || !std::isfinite(init_alpha)) fail("init_alpha must be a finite value > 0");
  if (target_entropy && !std::isfinite(*target_entropy)) fail("target_entropy must be finite");
  if (!(log_std_min < log_std_max)) fail("log_std_min must be < log_std_max");
  if (device.empty()) fail("device must be 'cpu' or 'cuda'");
}

SacOptions SacOptions::from_yaml(const YAML::Node& node) { return options_from_yaml<SacOptions>(node, "SacOptions"); }

YAML::Node SacOptions::to_yaml() const { return options_to_yaml(*this); }

torch::Tensor squashed_gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                         const torch::Tensor& pre_tanh, double scale) {
  const torch::Tensor z = (pre_tanh - mean) * torch::exp(-log_std);
  const torch::Tensor gauss = -0.5 * z.pow(2) - log_std - kHalfLog2Pi;
  // log |da/du| = log(scale) + log(1 - tanh(u)^2), in the overflow-free form
  const torch::Tensor log_det = std::log(scale) + 2.0 * (kLog2 - pre_tanh - torch::softplus(-2.0 * pre_tanh));
  return (gauss - log_det).sum(-1);
}

torch::Tensor sac_critic_target(const torch::Tensor& reward, const torch::Tensor& terminated,
                                const torch::Tensor& next_q_min, const torch::Tensor& next_log_prob, double alpha,
                                double gamma) {
  return reward + gamma * (1.0 - terminated) * (next_q_min - alpha * next_log_prob);
}

NStepReturn n_step_return(const std::vector<float>& reward, const std::vector<float>& terminated, int64_t capacity,
                          int64_t row, int64_t n, double gamma, const std::function<bool(int64_t)>& continues) {
  if (n < 1) throw std::invalid_argument("n_step_return: n must be >= 1");
  const int64_t rows = static_cast<int64_t>(reward.size());
  if (row < 0 || row >= rows || static_cast<int64_t>(terminated.size()) != rows || capacity < rows)
    throw std::invalid_argument("n_step_return: row " + std::to_string(row) + " outside the replay's " +
                                std::to_string(rows) + " rows");
  NStepReturn out;
  int64_t j = row;
  for (int64_t k = 0;; ++k) {
    out.reward += out.discount * static_cast<double>(reward[static_cast<size_t>(j)]);
    out.discount *= gamma;
    out.last = j;
    out.terminated = terminated[static_cast<size_t>(j)] != 0.0f;
    if (out.terminated || k + 1 >= n || !continues(j)) break;
    j = (j + 1) % capacity;
  }
  return out;
}

torch::Tensor sac_critic_loss(const torch::Tensor& q1, const torch::Tensor& q2, const torch::Tensor& target) {
  return torch::mse_loss(q1, target) + torch::mse_loss(q2, target);
}

torch::Tensor sac_actor_loss(const torch::Tensor& log_prob, const torch::Tensor& q_min, double alpha) {
  return (alpha * log_prob - q_min).mean();
}

torch::Tensor sac_alpha_loss(const torch::Tensor& log_alpha, const torch::Tensor& log_prob, double target_entropy) {
  return -(log_alpha * (log_prob.detach() + target_entropy)).mean();
}

// FIFO replay of (o, raw action, r, o', terminated), stored row-major in float; grows on demand up
// to the capacity, then overwrites the oldest row.
struct SacAgent::Replay {
  int obs_dim = 0;
  int act_dim = 0;
  int64_t capacity = 0;
  int64_t size = 0;
  int64_t next = 0;  ///< row written by the next add
  std::vector<float> obs, act, reward, next_obs, terminated;

  void add(const Transition& t) {
    const size_t row = static_cast<size_t>(next);
    if (size < capacity && next == size) {
      obs.insert(obs.end(), t.obs.begin(), t.obs.end());
      next_obs.insert(next_obs.end(), t.next_obs.begin(), t.next_obs.end());
      for (int i = 0; i < act_dim; ++i) act.push_back(static_cast<float>(t.act.raw[static_cast<size_t>(i)]));
      reward.push_back(static_cast<float>(t.reward));
      terminated.push_back(t.terminated ? 1.0f : 0.0f);
      ++size;
    } else {
      std::copy(t.obs.begin(), t.obs.end(), obs.begin() + static_cast<std::ptrdiff_t>(row * obs_dim));
      std::copy(t.next_obs.begin(), t.next_obs.end(), next_obs.begin() + static_cast<std::ptrdiff_t>(row * obs_dim));
      for (int i = 0; i < act_dim; ++i)
        act[row * act_dim + static_cast<size_t>(i)] = static_cast<float>(t.act.raw[static_cast<size_t>(i)]);
      reward[row] = static_cast<float>(t.reward);
      terminated[row] = t.terminated ? 1.0f : 0.0f;
    }
    next = (next + 1) % capacity;
  }

  /// Whether the row after row j holds the next step of j's episode: it is stored and not the
  /// oldest row (which the cursor `next` points at once the replay is full), j did not terminate,
  /// and its observation is j's next observation bit for bit (a new episode starts from a reset).
  bool continues(int64_t j) const {
    const int64_t k = (j + 1) % capacity;
    if (k == next || k >= size || terminated[static_cast<size_t>(j)] != 0.0f) return false;
    return std::equal(next_obs.begin() + j * obs_dim, next_obs.begin() + (j + 1) * obs_dim, obs.begin() + k * obs_dim);
  }
};

struct SacAgent::StepMetrics {
  bool finite = true;
  double critic_loss = 0, actor_loss = 0, alpha = 0, alpha_loss = 0, entropy = 0, q_mean = 0;
  double log_std = 0;        ///< mean policy log sigma (pre-tanh) over the batch and action components
  double abs_mean_action = 0;  ///< mean |tanh(mean)|: how far the deterministic action sits from 0
};

SacAgent::SacAgent(const ObservationSpec& spec, const SacOptions& options)
    : spec_(spec),
      options_(options),
      device_(torch::kCPU),
      rng_(options.seed),
      gen_(at::make_generator<at::CPUGeneratorImpl>(options.seed ^ 0x5ac5ac5ac5ac5acULL)) {
  options_.validate();
  device_ = parse_device(options_.device);
  obs_dim_ = spec.dim();
  act_dim_ = spec.action_dim;
  if (obs_dim_ <= 0) throw std::invalid_argument("SacAgent: observation spec has no entries");
  if (act_dim_ != Action::kDim)
    throw std::invalid_argument("SacAgent: action_dim must be " + std::to_string(Action::kDim));
  const auto& b = spec.action_bounds;
  if (!(b.high > b.low)) throw std::invalid_argument("SacAgent: action bounds need high > low");
  action_scale_ = 0.5 * (b.high - b.low);
  action_bias_ = 0.5 * (b.high + b.low);
  target_entropy_ = options_.target_entropy ? *options_.target_entropy : -static_cast<double>(act_dim_);

  const MlpActivation activation = parse_mlp_activation(options_.activation);
  with_seeded_default_generator(options_.seed, [&] {
    actor_ = Mlp(obs_dim_, options_.hidden_sizes, 2 * act_dim_, activation);
    q1_ = Mlp(obs_dim_ + act_dim_, options_.hidden_sizes, 1, activation, options_.critic_layer_norm);
    q2_ = Mlp(obs_dim_ + act_dim_, options_.hidden_sizes, 1, activation, options_.critic_layer_norm);
  });
  q1_target_ = Mlp(obs_dim_ + act_dim_, options_.hidden_sizes, 1, activation, options_.critic_layer_norm);
  q2_target_ = Mlp(obs_dim_ + act_dim_, options_.hidden_sizes, 1, activation, options_.critic_layer_norm);
  soft_update(*q1_target_, *q1_, 1.0);
  soft_update(*q2_target_, *q2_, 1.0);
  const torch::ScalarType compute_dtype = parse_compute_dtype(options_.compute_dtype);
  for (auto* m : {&actor_, &q1_, &q2_, &q1_target_, &q2_target_}) {
    (*m)->to(device_);
    (*m)->set_compute_dtype(compute_dtype);
  }
  for (auto& p : q1_target_->parameters()) p.requires_grad_(false);
  for (auto& p : q2_target_->parameters()) p.requires_grad_(false);
  log_alpha_ = torch::full({}, std::log(options_.init_alpha), torch::TensorOptions().dtype(torch::kFloat32))
                   .to(device_)
                   .requires_grad_(true);

  actor_opt_ = std::make_unique<torch::optim::Adam>(actor_->parameters(), torch::optim::AdamOptions(options_.actor_lr));
  critic_params_ = q1_->parameters();
  for (auto& p : q2_->parameters()) critic_params_.push_back(p);
  critic_opt_ = std::make_unique<torch::optim::Adam>(critic_params_, torch::optim::AdamOptions(options_.critic_lr));
  alpha_opt_ = std::make_unique<torch::optim::Adam>(std::vector<torch::Tensor>{log_alpha_},
                                                    torch::optim::AdamOptions(options_.alpha_lr));

  replay_ = std::make_unique<Replay>();
  replay_->obs_dim = obs_dim_;
  replay_->act_dim = act_dim_;
  replay_->capacity = options_.replay_capacity;
}

SacAgent::~SacAgent() = default;

int64_t SacAgent::replay_size() const { return replay_->size; }

double SacAgent::alpha() const { return std::exp(log_alpha_.item<double>()); }

SquashedGaussian SacAgent::policy(const torch::Tensor& obs) {
  const torch::Tensor out = actor_->forward(obs);
  const auto parts = out.chunk(2, -1);
  SquashedGaussian g;
  g.mean = parts[0];
  // rescale tanh(raw) into [log_std_min, log_std_max] (smooth, never saturates hard)
  g.log_std = options_.log_std_min + 0.5 * (options_.log_std_max - options_.log_std_min) * (torch::tanh(parts[1]) + 1.0);
  return g;
}

ActOutput SacAgent::act(const std::vector<float>& obs, bool explore) {
  if (static_cast<int>(obs.size()) != obs_dim_)
    throw std::invalid_argument("SacAgent::act: expected " + std::to_string(obs_dim_) + " observation values, got " +
                                std::to_string(obs.size()));
  std::array<double, Action::kDim> a{};
  if (explore && env_steps_ < options_.warmup_steps) {
    std::uniform_real_distribution<double> uniform(spec_.action_bounds.low, spec_.action_bounds.high);
    for (auto& v : a) v = uniform(rng_);
  } else {
    torch::NoGradGuard no_grad;
    const SquashedGaussian g = policy(to_batch(obs, 1, obs_dim_, device_));
    torch::Tensor u = g.mean;
    if (explore) {
      const torch::Tensor noise = torch::randn({1, act_dim_}, gen_, torch::kFloat32).to(device_);
      u = g.mean + torch::exp(g.log_std) * noise;
    }
    const torch::Tensor squashed = (torch::tanh(u) * action_scale_ + action_bias_).to(torch::kCPU).to(torch::kFloat64);
    for (int i = 0; i < act_dim_; ++i) a[static_cast<size_t>(i)] = squashed[0][i].item<double>();
  }
  for (auto& v : a) v = std::clamp(v, spec_.action_bounds.low, spec_.action_bounds.high);
  ActOutput out;
  out.action = Action::from_array(a);
  out.raw = a;
  return out;
}

ActDiagnosis SacAgent::diagnose(const std::vector<float>& obs) {
  if (static_cast<int>(obs.size()) != obs_dim_)
    throw std::invalid_argument("SacAgent::diagnose: expected " + std::to_string(obs_dim_) +
                                " observation values, got " + std::to_string(obs.size()));
  torch::AutoGradMode grad_on(true);
  const torch::Tensor x = to_batch(obs, 1, obs_dim_, device_).requires_grad_(true);
  const torch::Tensor action = torch::tanh(policy(x).mean) * action_scale_ + action_bias_;  // [1, A]
  ActDiagnosis out;
  out.saliency = action_saliency(action, x);
  return out;
}

void SacAgent::observe(const Transition& transition) {
  if (static_cast<int>(transition.obs.size()) != obs_dim_ || static_cast<int>(transition.next_obs.size()) != obs_dim_)
    throw std::invalid_argument("SacAgent::observe: obs and next_obs must have " + std::to_string(obs_dim_) +
                                " values");
  replay_->add(transition);
  ++env_steps_;
  ++pending_steps_;
}

SacAgent::StepMetrics SacAgent::gradient_step() {
  const Replay& r = *replay_;
  const int64_t B = options_.batch_size;
  std::vector<float> obs(static_cast<size_t>(B * obs_dim_)), next_obs(obs.size()), act(static_cast<size_t>(B * act_dim_));
  std::vector<float> reward(static_cast<size_t>(B)), term(static_cast<size_t>(B));
  std::vector<float> discount(options_.n_step > 1 ? static_cast<size_t>(B) : 0);  // gamma^m per row (n_step > 1)
  std::uniform_int_distribution<int64_t> pick(0, r.size - 1);
  const auto continues = [&r](int64_t j) { return r.continues(j); };
  for (int64_t b = 0; b < B; ++b) {
    const int64_t i = pick(rng_);
    std::copy_n(r.obs.begin() + i * obs_dim_, obs_dim_, obs.begin() + b * obs_dim_);
    std::copy_n(r.act.begin() + i * act_dim_, act_dim_, act.begin() + b * act_dim_);
    int64_t last = i;
    if (options_.n_step == 1) {
      reward[static_cast<size_t>(b)] = r.reward[static_cast<size_t>(i)];
      term[static_cast<size_t>(b)] = r.terminated[static_cast<size_t>(i)];
    } else {
      const NStepReturn n = n_step_return(r.reward, r.terminated, r.capacity, i, options_.n_step, options_.gamma, continues);
      reward[static_cast<size_t>(b)] = static_cast<float>(n.reward);
      term[static_cast<size_t>(b)] = n.terminated ? 1.0f : 0.0f;
      discount[static_cast<size_t>(b)] = static_cast<float>(n.discount);
      last = n.last;
    }
    std::copy_n(r.next_obs.begin() + last * obs_dim_, obs_dim_, next_obs.begin() + b * obs_dim_);
  }
  const torch::Tensor o = to_batch(obs, B, obs_dim_, device_);
  const torch::Tensor o2 = to_batch(next_obs, B, obs_dim_, device_);
  const torch::Tensor a = to_batch(act, B, act_dim_, device_);
  const torch::Tensor rew = to_batch(reward, B, 1, device_).squeeze(-1);
  const torch::Tensor done = to_batch(term, B, 1, device_).squeeze(-1);
  const double alpha = std::exp(log_alpha_.item<double>());

  // critic: soft Bellman target from the target networks and a fresh next action
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    const SquashedGaussian g2 = policy(o2);
    const torch::Tensor u2 = g2.mean + torch::exp(g2.log_std) * torch::randn({B, act_dim_}, gen_, torch::kFloat32).to(device_);
    const torch::Tensor a2 = torch::tanh(u2) * action_scale_ + action_bias_;
    const torch::Tensor logp2 = squashed_gaussian_log_prob(g2.mean, g2.log_std, u2, action_scale_);
    const torch::Tensor x2 = torch::cat({o2, a2}, -1);
    const torch::Tensor q_next = torch::min(q1_target_->forward(x2), q2_target_->forward(x2)).squeeze(-1);
    // n_step 1: sac_critic_target's y; otherwise the same with gamma^m per row
    target = options_.n_step == 1
                 ? sac_critic_target(rew, done, q_next, logp2, alpha, options_.gamma)
                 : rew + to_batch(discount, B, 1, device_).squeeze(-1) * (1.0 - done) * (q_next - alpha * logp2);
  }
  // Both critic passes below see the same observation, so each critic's product with it is made
  // once: Q(o, a) = forward_with_head(head_product(o), a), the same function as forward(cat(o, a)).
  const torch::Tensor head1 = q1_->head_product(o);
  const torch::Tensor head2 = q2_->head_product(o);
  const torch::Tensor q1 = q1_->forward_with_head(head1, a).squeeze(-1);
  const torch::Tensor q2 = q2_->forward_with_head(head2, a).squeeze(-1);
  const torch::Tensor critic_loss = sac_critic_loss(q1, q2, target);

  // actor (and temperature) against the same, not yet updated critics, which are kept out of the graph
  const SquashedGaussian g = policy(o);
  const torch::Tensor u = g.mean + torch::exp(g.log_std) * torch::randn({B, act_dim_}, gen_, torch::kFloat32).to(device_);
  const torch::Tensor a_pi = torch::tanh(u) * action_scale_ + action_bias_;
  const torch::Tensor logp = squashed_gaussian_log_prob(g.mean, g.log_std, u, action_scale_);
  for (auto& p : critic_params_) p.requires_grad_(false);
  const torch::Tensor q_pi =
      torch::min(q1_->forward_with_head(head1.detach(), a_pi), q2_->forward_with_head(head2.detach(), a_pi)).squeeze(-1);
  for (auto& p : critic_params_) p.requires_grad_(true);
  const torch::Tensor actor_loss = sac_actor_loss(logp, q_pi, alpha);
  const torch::Tensor alpha_loss = sac_alpha_loss(log_alpha_, logp, target_entropy_);

  StepMetrics m;
  m.critic_loss = critic_loss.item<double>();
  m.actor_loss = actor_loss.item<double>();
  m.alpha_loss = alpha_loss.item<double>();
  m.entropy = -logp.mean().item<double>();
  m.q_mean = q1.mean().item<double>();
  m.log_std = g.log_std.mean().item<double>();
  m.abs_mean_action = torch::tanh(g.mean).abs().mean().item<double>();
  if (!std::isfinite(m.critic_loss) || !std::isfinite(m.actor_loss) || !std::isfinite(m.alpha_loss)) {
    m.finite = false;
    return m;
  }

  critic_opt_->zero_grad();
  actor_opt_->zero_grad();
  alpha_opt_->zero_grad();
  critic_loss.backward();
  actor_loss.backward();
  if (options_.auto_entropy) alpha_loss.backward();
  std::vector<torch::Tensor> all = critic_params_;
  for (auto& p : actor_->parameters()) all.push_back(p);
  all.push_back(log_alpha_);
  if (!gradients_finite(all)) {
    m.finite = false;
    return m;
  }
  fused_adam_step(*critic_opt_);
  fused_adam_step(*actor_opt_);
  if (options_.auto_entropy) fused_adam_step(*alpha_opt_);
  soft_update(*q1_target_, *q1_, options_.tau);
  soft_update(*q2_target_, *q2_, options_.tau);
  m.alpha = std::exp(log_alpha_.item<double>());
  return m;
}

UpdateResult SacAgent::update() {
  UpdateResult result;
  const int64_t due = pending_steps_ * options_.updates_per_step;
  pending_steps_ = 0;
  if (env_steps_ < options_.warmup_steps || replay_->size < options_.batch_size || due == 0) return result;
  StepMetrics sum;
  for (int64_t k = 0; k < due; ++k) {
    const StepMetrics m = gradient_step();
    if (!m.finite) {
      ++result.num_skipped_nonfinite;
      ++num_skipped_nonfinite_;
      continue;
    }
    ++result.num_updates;
    ++gradient_steps_;
    sum.critic_loss += m.critic_loss;
    sum.actor_loss += m.actor_loss;
    sum.alpha += m.alpha;
    sum.alpha_loss += m.alpha_loss;
    sum.entropy += m.entropy;
    sum.q_mean += m.q_mean;
    sum.log_std += m.log_std;
    sum.abs_mean_action += m.abs_mean_action;
  }
  if (result.num_updates > 0) {
    const double n = result.num_updates;
    result.metrics = {{"sac/critic_loss", sum.critic_loss / n}, {"sac/actor_loss", sum.actor_loss / n},
                      {"sac/alpha", sum.alpha / n},             {"sac/alpha_loss", sum.alpha_loss / n},
                      {"sac/entropy", sum.entropy / n},         {"sac/q_mean", sum.q_mean / n},
                      {"sac/log_std", sum.log_std / n},         {"sac/abs_mean_action", sum.abs_mean_action / n}};
  }
  return result;
}

void SacAgent::save(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  const Replay& r = *replay_;
  // replay first: the main file records the replay size it expects, so a crash between the two
  // writes is detected on load
  {
    torch::serialize::OutputArchive ar;
    auto rows = [](const std::vector<float>& v, int64_t n, int64_t d) {
      return torch::from_blob(const_cast<float*>(v.data()), {n, d}, torch::kFloat32).clone();
    };
    ar.write("obs", rows(r.obs, r.size, obs_dim_));
    ar.write("next_obs", rows(r.next_obs, r.size, obs_dim_));
    ar.write("act", rows(r.act, r.size, act_dim_));
    ar.write("reward", rows(r.reward, r.size, 1));
    ar.write("terminated", rows(r.terminated, r.size, 1));
    write_counter(ar, "size", r.size);
    write_counter(ar, "next", r.next);
    save_archive_atomically(ar, dir + "/sac_replay.pt");
  }
  torch::serialize::OutputArchive ar;
  write_module(ar, "actor", *actor_);
  write_module(ar, "q1", *q1_);
  write_module(ar, "q2", *q2_);
  write_module(ar, "q1_target", *q1_target_);
  write_module(ar, "q2_target", *q2_target_);
  ar.write("log_alpha", log_alpha_.detach().to(torch::kCPU));
  write_optimizer(ar, "actor_opt", *actor_opt_);
  write_optimizer(ar, "critic_opt", *critic_opt_);
  write_optimizer(ar, "alpha_opt", *alpha_opt_);
  write_rng(ar, "rng", rng_);
  at::Generator gen = gen_;  // shares the generator state
  write_generator(ar, "torch_gen", gen);
  write_counter(ar, "obs_dim", obs_dim_);
  write_counter(ar, "act_dim", act_dim_);
  write_counter(ar, "env_steps", env_steps_);
  write_counter(ar, "pending_steps", pending_steps_);
  write_counter(ar, "gradient_steps", gradient_steps_);
  write_counter(ar, "num_skipped_nonfinite", num_skipped_nonfinite_);
  write_counter(ar, "replay_size", r.size);
  save_archive_atomically(ar, dir + "/sac.pt");
}

void SacAgent::load(const std::string& dir) {
  torch::serialize::InputArchive ar, rar;
  load_archive(ar, dir + "/sac.pt");
  load_archive(rar, dir + "/sac_replay.pt");
  try {
    if (read_counter(ar, "obs_dim") != obs_dim_ || read_counter(ar, "act_dim") != act_dim_)
      throw std::runtime_error("checkpoint " + dir + " was written for different observation/action sizes");
    const int64_t size = read_counter(rar, "size");
    if (size != read_counter(ar, "replay_size"))
      throw std::runtime_error("checkpoint " + dir + ": sac_replay.pt does not match sac.pt (interrupted save?)");
    if (size > options_.replay_capacity)
      throw std::runtime_error("checkpoint " + dir + ": replay holds more transitions than replay_capacity");
    const int64_t next = read_counter(rar, "next");

    read_module(ar, "actor", *actor_, device_);
    read_module(ar, "q1", *q1_, device_);
    read_module(ar, "q2", *q2_, device_);
    read_module(ar, "q1_target", *q1_target_, device_);
    read_module(ar, "q2_target", *q2_target_, device_);
    torch::Tensor log_alpha;
    ar.read("log_alpha", log_alpha);
    {
      torch::NoGradGuard no_grad;
      log_alpha_.copy_(log_alpha.reshape_as(log_alpha_));
    }
    read_optimizer(ar, "actor_opt", *actor_opt_);
    read_optimizer(ar, "critic_opt", *critic_opt_);
    read_optimizer(ar, "alpha_opt", *alpha_opt_);
    read_rng(ar, "rng", &rng_);
    read_generator(ar, "torch_gen", gen_);
    env_steps_ = read_counter(ar, "env_steps");
    pending_steps_ = read_counter(ar, "pending_steps");
    gradient_steps_ = read_counter(ar, "gradient_steps");
    num_skipped_nonfinite_ = read_counter(ar, "num_skipped_nonfinite");

    auto rows = [&](const char* key, int64_t d) {
      torch::Tensor t;
      rar.read(key, t);
      t = t.to(torch::kCPU).to(torch::kFloat32).contiguous();
      if (t.numel() != size * d) throw std::runtime_error(std::string("checkpoint: replay field '") + key + "' has wrong size");
      return std::vector<float>(t.data_ptr<float>(), t.data_ptr<float>() + t.numel());
    };
    Replay& r = *replay_;
    r.obs = rows("obs", obs_dim_);
    r.next_obs = rows("next_obs", obs_dim_);
    r.act = rows("act", act_dim_);
    r.reward = rows("reward", 1);
    r.terminated = rows("terminated", 1);
    r.size = size;
    r.next = next % r.capacity;
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + dir + " is incomplete or corrupt: " + e.what_without_backtrace());
  }
}

}  // namespace lidarad::model
