#include "model/ppo.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <ATen/CPUGeneratorImpl.h>

#include "model/checkpoint.h"

namespace lidarad::model {

namespace {

constexpr double kHalfLog2Pi = 0.91893853320467274178;

torch::Tensor rows_tensor(const std::vector<float>& values, int64_t rows, int64_t cols) {
  return torch::from_blob(const_cast<float*>(values.data()), {rows, cols}, torch::kFloat32).clone();
}

std::vector<float> tensor_values(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU).to(torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace

void PpoOptions::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("PpoOptions: " + what); };
  if (hidden_sizes.empty()) fail("hidden_sizes must list at least one layer");
  for (auto h : hidden_sizes)
    if (h <= 0) fail("hidden_sizes must be positive");
  parse_mlp_activation(activation);
  if (!(learning_rate > 0)) fail("learning_rate must be > 0");
  if (!(adam_eps > 0)) fail("adam_eps must be > 0");
  if (rollout_length < 2) fail("rollout_length must be >= 2");
  if (num_epochs < 1) fail("num_epochs must be >= 1");
  if (minibatch_size < 2) fail("minibatch_size must be >= 2");
  if (!(gamma >= 0 && gamma <= 1)) fail("gamma must lie in [0, 1]");
  if (!(gae_lambda >= 0 && gae_lambda <= 1)) fail("gae_lambda must lie in [0, 1]");
  if (!(clip_range > 0)) fail("clip_range must be > 0");
  if (!(value_coef >= 0)) fail("value_coef must be >= 0");
  if (!(entropy_coef >= 0)) fail("entropy_coef must be >= 0");
  if (!(max_grad_norm >= 0)) fail("max_grad_norm must be >= 0 (0 disables clipping)");
  if (!(obs_clip > 0)) fail("obs_clip must be > 0");
  if (!std::isfinite(init_log_std)) fail("init_log_std must be finite");
  if (device.empty()) fail("device must be 'cpu' or 'cuda'");
}

PpoOptions PpoOptions::from_yaml(const YAML::Node& node) { return options_from_yaml<PpoOptions>(node, "PpoOptions"); }

YAML::Node PpoOptions::to_yaml() const { return options_to_yaml(*this); }

GaeResult compute_gae(const std::vector<double>& rewards, const std::vector<double>& values,
                      const std::vector<double>& next_values, const std::vector<bool>& terminated,
                      const std::vector<bool>& truncated, double gamma, double lambda) {
  const size_t T = rewards.size();
  if (values.size() != T || next_values.size() != T || terminated.size() != T || truncated.size() != T)
    throw std::invalid_argument("compute_gae: rewards, values, next_values, terminated and truncated must all have " +
                                std::to_string(T) + " entries");
  GaeResult out;
  out.advantages.assign(T, 0.0);
  out.returns.assign(T, 0.0);
  double next_adv = 0.0;
  for (size_t k = T; k-- > 0;) {
    const double not_term = terminated[k] ? 0.0 : 1.0;
    const double not_done = (terminated[k] || truncated[k]) ? 0.0 : 1.0;
    const double delta = rewards[k] + gamma * not_term * next_values[k] - values[k];
    next_adv = delta + gamma * lambda * not_done * next_adv;
    out.advantages[k] = next_adv;
    out.returns[k] = next_adv + values[k];
  }
  return out;
}

torch::Tensor ppo_clip_loss(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob,
                            const torch::Tensor& advantages, double clip_range) {
  const torch::Tensor ratio = torch::exp(log_prob - old_log_prob);
  const torch::Tensor unclipped = ratio * advantages;
  const torch::Tensor clipped = torch::clamp(ratio, 1.0 - clip_range, 1.0 + clip_range) * advantages;
  return -torch::min(unclipped, clipped).mean();
}

double ppo_clip_fraction(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob, double clip_range) {
  torch::NoGradGuard no_grad;
  const torch::Tensor ratio = torch::exp(log_prob - old_log_prob);
  return ((ratio - 1.0).abs() > clip_range).to(torch::kFloat64).mean().item<double>();
}

double ppo_approx_kl(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob) {
  torch::NoGradGuard no_grad;
  const torch::Tensor log_ratio = log_prob - old_log_prob;
  return ((torch::exp(log_ratio) - 1.0) - log_ratio).to(torch::kFloat64).mean().item<double>();
}

torch::Tensor normalize_advantages(const torch::Tensor& advantages) {
  if (advantages.numel() < 2) return advantages;
  return (advantages - advantages.mean()) / (advantages.std() + 1e-8);
}

torch::Tensor gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std, const torch::Tensor& x) {
  const torch::Tensor z = (x - mean) * torch::exp(-log_std);
  return (-0.5 * z.pow(2) - log_std - kHalfLog2Pi).sum(-1);
}

torch::Tensor gaussian_entropy(const torch::Tensor& log_std) { return (0.5 + kHalfLog2Pi + log_std).sum(-1); }

// The transitions collected since the last update, in collection order, on the CPU.
struct PpoAgent::Rollout {
  std::vector<float> obs;       ///< [T, D], normalised with the statistics act() used
  std::vector<float> next_obs;  ///< [T, D], as the env returned them (normalised at update time)
  std::vector<float> raw;       ///< [T, A], unclipped policy samples
  std::vector<float> reward;    ///< [T]
  std::vector<float> terminated, truncated;  ///< [T], 0/1
  int64_t size = 0;

  void clear() {
    obs.clear();
    next_obs.clear();
    raw.clear();
    reward.clear();
    terminated.clear();
    truncated.clear();
    size = 0;
  }
};

PpoAgent::PpoAgent(const ObservationSpec& spec, const PpoOptions& options)
    : spec_(spec),
      options_(options),
      device_(torch::kCPU),
      obs_rms_(std::max(1, spec.dim())),
      gen_(at::make_generator<at::CPUGeneratorImpl>(options.seed ^ 0x9e3779b97f4a7c15ULL)) {
  options_.validate();
  device_ = parse_device(options_.device);
  obs_dim_ = spec.dim();
  act_dim_ = spec.action_dim;
  if (obs_dim_ <= 0) throw std::invalid_argument("PpoAgent: observation spec has no entries");
  if (act_dim_ != Action::kDim)
    throw std::invalid_argument("PpoAgent: action_dim must be " + std::to_string(Action::kDim));
  if (!(spec.action_bounds.high > spec.action_bounds.low))
    throw std::invalid_argument("PpoAgent: action bounds need high > low");

  const MlpActivation activation = parse_mlp_activation(options_.activation);
  with_seeded_default_generator(options_.seed, [&] {
    actor_ = Mlp(obs_dim_, options_.hidden_sizes, act_dim_, activation);
    critic_ = Mlp(obs_dim_, options_.hidden_sizes, 1, activation);
    if (options_.orthogonal_init) {
      actor_->orthogonal_init(std::sqrt(2.0), 0.01);
      critic_->orthogonal_init(std::sqrt(2.0), 1.0);
    }
  });
  actor_->to(device_);
  critic_->to(device_);
  log_std_ = torch::full({act_dim_}, options_.init_log_std, torch::kFloat32).to(device_).requires_grad_(true);

  params_ = actor_->parameters();
  for (auto& p : critic_->parameters()) params_.push_back(p);
  params_.push_back(log_std_);
  opt_ = std::make_unique<torch::optim::Adam>(params_,
                                              torch::optim::AdamOptions(options_.learning_rate).eps(options_.adam_eps));
  rollout_ = std::make_unique<Rollout>();
}

PpoAgent::~PpoAgent() = default;

int64_t PpoAgent::rollout_size() const { return rollout_->size; }

std::vector<float> PpoAgent::normalized(const std::vector<float>& obs) const {
  return options_.normalize_observations ? obs_rms_.normalize(obs, options_.obs_clip) : obs;
}

ActOutput PpoAgent::act(const std::vector<float>& obs, bool explore) {
  if (static_cast<int>(obs.size()) != obs_dim_)
    throw std::invalid_argument("PpoAgent::act: expected " + std::to_string(obs_dim_) + " observation values, got " +
                                std::to_string(obs.size()));
  torch::NoGradGuard no_grad;
  const std::vector<float> x = normalized(obs);
  torch::Tensor sample = actor_->forward(rows_tensor(x, 1, obs_dim_).to(device_));
  if (explore) {
    const torch::Tensor noise = torch::randn({1, act_dim_}, gen_, torch::kFloat32).to(device_);
    sample = sample + torch::exp(log_std_) * noise;
  }
  const std::vector<float> raw = tensor_values(sample);
  ActOutput out;
  std::array<double, Action::kDim> clipped{};
  for (int i = 0; i < act_dim_; ++i) {
    out.raw[static_cast<size_t>(i)] = raw[static_cast<size_t>(i)];
    clipped[static_cast<size_t>(i)] =
        std::clamp(static_cast<double>(raw[static_cast<size_t>(i)]), spec_.action_bounds.low, spec_.action_bounds.high);
  }
  out.action = Action::from_array(clipped);
  return out;
}

void PpoAgent::observe(const Transition& transition) {
  if (static_cast<int>(transition.obs.size()) != obs_dim_ || static_cast<int>(transition.next_obs.size()) != obs_dim_)
    throw std::invalid_argument("PpoAgent::observe: obs and next_obs must have " + std::to_string(obs_dim_) +
                                " values");
  Rollout& r = *rollout_;
  const std::vector<float> x = normalized(transition.obs);
  r.obs.insert(r.obs.end(), x.begin(), x.end());
  r.next_obs.insert(r.next_obs.end(), transition.next_obs.begin(), transition.next_obs.end());
  for (int i = 0; i < act_dim_; ++i) r.raw.push_back(static_cast<float>(transition.act.raw[static_cast<size_t>(i)]));
  r.reward.push_back(static_cast<float>(transition.reward));
  r.terminated.push_back(transition.terminated ? 1.0f : 0.0f);
  r.truncated.push_back(transition.truncated ? 1.0f : 0.0f);
  ++r.size;
  if (options_.normalize_observations) obs_rms_.update(transition.obs);
  ++env_steps_;
}

UpdateResult PpoAgent::update() {
  UpdateResult result;
  Rollout& r = *rollout_;
  if (r.size < options_.rollout_length) return result;
  const int64_t T = r.size;

  // old log-probs, values and bootstrap values under the policy that collected the rollout
  std::vector<float> next_norm;
  next_norm.reserve(r.next_obs.size());
  for (int64_t t = 0; t < T; ++t) {
    const std::vector<float> o(r.next_obs.begin() + t * obs_dim_, r.next_obs.begin() + (t + 1) * obs_dim_);
    const std::vector<float> x = normalized(o);
    next_norm.insert(next_norm.end(), x.begin(), x.end());
  }
  const torch::Tensor obs = rows_tensor(r.obs, T, obs_dim_).to(device_);
  const torch::Tensor raw = rows_tensor(r.raw, T, act_dim_).to(device_);
  torch::Tensor old_logp, values_t, next_values_t;
  {
    torch::NoGradGuard no_grad;
    old_logp = gaussian_log_prob(actor_->forward(obs), log_std_, raw);
    values_t = critic_->forward(obs).squeeze(-1);
    next_values_t = critic_->forward(rows_tensor(next_norm, T, obs_dim_).to(device_)).squeeze(-1);
  }
  const std::vector<float> v = tensor_values(values_t), nv = tensor_values(next_values_t);
  std::vector<double> rewards(r.reward.begin(), r.reward.end()), values(v.begin(), v.end()),
      next_values(nv.begin(), nv.end());
  std::vector<bool> term(static_cast<size_t>(T)), trunc(static_cast<size_t>(T));
  for (int64_t t = 0; t < T; ++t) {
    term[static_cast<size_t>(t)] = r.terminated[static_cast<size_t>(t)] > 0.5f;
    trunc[static_cast<size_t>(t)] = r.truncated[static_cast<size_t>(t)] > 0.5f;
  }
  const GaeResult gae = compute_gae(rewards, values, next_values, term, trunc, options_.gamma, options_.gae_lambda);
  const auto f64 = torch::TensorOptions().dtype(torch::kFloat64);
  const torch::Tensor adv_all = torch::tensor(gae.advantages, f64).to(torch::kFloat32).to(device_);
  const torch::Tensor ret_all = torch::tensor(gae.returns, f64).to(torch::kFloat32).to(device_);

  double sum_pg = 0, sum_v = 0, sum_ent = 0, sum_kl = 0, sum_clip = 0, sum_gn = 0;
  const int64_t M = options_.minibatch_size;
  for (int64_t epoch = 0; epoch < options_.num_epochs; ++epoch) {
    const torch::Tensor perm = torch::randperm(T, gen_, torch::kLong).to(device_);
    for (int64_t start = 0; start < T; start += M) {
      const torch::Tensor idx = perm.slice(0, start, std::min(start + M, T));
      const torch::Tensor mb_obs = obs.index_select(0, idx);
      const torch::Tensor mb_raw = raw.index_select(0, idx);
      const torch::Tensor mb_old = old_logp.index_select(0, idx);
      torch::Tensor mb_adv = adv_all.index_select(0, idx);
      if (options_.normalize_advantages) mb_adv = normalize_advantages(mb_adv);
      const torch::Tensor mb_ret = ret_all.index_select(0, idx);

      const torch::Tensor logp = gaussian_log_prob(actor_->forward(mb_obs), log_std_, mb_raw);
      const torch::Tensor pg_loss = ppo_clip_loss(logp, mb_old, mb_adv, options_.clip_range);
      const torch::Tensor v_loss = torch::mse_loss(critic_->forward(mb_obs).squeeze(-1), mb_ret);
      const torch::Tensor entropy = gaussian_entropy(log_std_);
      const torch::Tensor loss = pg_loss + options_.value_coef * v_loss - options_.entropy_coef * entropy;

      const double loss_value = loss.item<double>();
      if (!std::isfinite(loss_value)) {
        ++result.num_skipped_nonfinite;
        continue;
      }
      opt_->zero_grad();
      loss.backward();
      double grad_norm = 0.0;
      if (options_.max_grad_norm > 0) {
        grad_norm = torch::nn::utils::clip_grad_norm_(params_, options_.max_grad_norm);
      } else {
        double sq = 0.0;
        for (const auto& p : params_)
          if (p.grad().defined()) sq += p.grad().pow(2).sum().item<double>();
        grad_norm = std::sqrt(sq);
      }
      if (!std::isfinite(grad_norm)) {
        opt_->zero_grad();
        ++result.num_skipped_nonfinite;
        continue;
      }
      opt_->step();
      ++result.num_updates;
      sum_pg += pg_loss.item<double>();
      sum_v += v_loss.item<double>();
      sum_ent += entropy.item<double>();
      sum_kl += ppo_approx_kl(logp, mb_old);
      sum_clip += ppo_clip_fraction(logp, mb_old, options_.clip_range);
      sum_gn += grad_norm;
    }
  }
  num_skipped_nonfinite_ += result.num_skipped_nonfinite;
  gradient_steps_ += result.num_updates;

  if (result.num_updates > 0) {
    const double n = result.num_updates;
    // explained variance of the pre-update values w.r.t. the GAE returns
    const double var_ret = ret_all.var().item<double>();
    const double ev = var_ret > 0 ? 1.0 - (ret_all - values_t).var().item<double>() / var_ret : 0.0;
    const double sigma = torch::exp(log_std_).mean().item<double>();
    result.metrics = {{"ppo/policy_loss", sum_pg / n}, {"ppo/value_loss", sum_v / n},
                      {"ppo/entropy", sum_ent / n},    {"ppo/approx_kl", sum_kl / n},
                      {"ppo/clip_fraction", sum_clip / n}, {"ppo/grad_norm", sum_gn / n},
                      {"ppo/explained_variance", ev},  {"ppo/std", sigma}};
  }
  r.clear();
  return result;
}

void PpoAgent::save(const std::string& dir) const {
  std::filesystem::create_directories(dir);
  const Rollout& r = *rollout_;
  torch::serialize::OutputArchive ar;
  write_module(ar, "actor", *actor_);
  write_module(ar, "critic", *critic_);
  ar.write("log_std", log_std_.detach().to(torch::kCPU));
  write_optimizer(ar, "opt", *opt_);
  obs_rms_.save(ar, "obs_rms");
  ar.write("rollout/obs", rows_tensor(r.obs, r.size, obs_dim_));
  ar.write("rollout/next_obs", rows_tensor(r.next_obs, r.size, obs_dim_));
  ar.write("rollout/raw", rows_tensor(r.raw, r.size, act_dim_));
  ar.write("rollout/reward", rows_tensor(r.reward, r.size, 1));
  ar.write("rollout/terminated", rows_tensor(r.terminated, r.size, 1));
  ar.write("rollout/truncated", rows_tensor(r.truncated, r.size, 1));
  write_counter(ar, "rollout/size", r.size);
  at::Generator gen = gen_;  // shares the generator state
  write_generator(ar, "torch_gen", gen);
  write_counter(ar, "obs_dim", obs_dim_);
  write_counter(ar, "act_dim", act_dim_);
  write_counter(ar, "env_steps", env_steps_);
  write_counter(ar, "gradient_steps", gradient_steps_);
  write_counter(ar, "num_skipped_nonfinite", num_skipped_nonfinite_);
  save_archive_atomically(ar, dir + "/ppo.pt");
}

void PpoAgent::load(const std::string& dir) {
  torch::serialize::InputArchive ar;
  load_archive(ar, dir + "/ppo.pt");
  try {
    if (read_counter(ar, "obs_dim") != obs_dim_ || read_counter(ar, "act_dim") != act_dim_)
      throw std::runtime_error("checkpoint " + dir + " was written for different observation/action sizes");
    read_module(ar, "actor", *actor_, device_);
    read_module(ar, "critic", *critic_, device_);
    torch::Tensor log_std;
    ar.read("log_std", log_std);
    if (log_std.numel() != act_dim_) throw std::runtime_error("checkpoint " + dir + ": log_std has the wrong size");
    {
      torch::NoGradGuard no_grad;
      log_std_.copy_(log_std.to(log_std_.device()).reshape_as(log_std_));
    }
    read_optimizer(ar, "opt", *opt_);
    obs_rms_.load(ar, "obs_rms");
    Rollout& r = *rollout_;
    const int64_t size = read_counter(ar, "rollout/size");
    auto rows = [&](const std::string& key, int64_t d) {
      torch::Tensor t;
      ar.read(key, t);
      if (t.numel() != size * d) throw std::runtime_error("checkpoint " + dir + ": '" + key + "' has the wrong size");
      return tensor_values(t);
    };
    r.obs = rows("rollout/obs", obs_dim_);
    r.next_obs = rows("rollout/next_obs", obs_dim_);
    r.raw = rows("rollout/raw", act_dim_);
    r.reward = rows("rollout/reward", 1);
    r.terminated = rows("rollout/terminated", 1);
    r.truncated = rows("rollout/truncated", 1);
    r.size = size;
    read_generator(ar, "torch_gen", gen_);
    env_steps_ = read_counter(ar, "env_steps");
    gradient_steps_ = read_counter(ar, "gradient_steps");
    num_skipped_nonfinite_ = read_counter(ar, "num_skipped_nonfinite");
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint " + dir + " is incomplete or corrupt: " + e.what_without_backtrace());
  }
}

}  // namespace lidarad::model
