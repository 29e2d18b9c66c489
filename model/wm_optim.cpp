#include "model/wm_optim.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/checkpoint.h"

namespace lidarad::model::wm {

WorldModelOptimizer::WorldModelOptimizer(std::vector<torch::Tensor> params, const OptimizerOptions& options,
                                         std::vector<double> lr_scales)
    : options_(options), params_(std::move(params)), lr_scales_(std::move(lr_scales)) {
  if (options.kind != "laprop" && options.kind != "adam") {
    throw std::invalid_argument("WorldModelOptimizer: kind must be 'laprop' or 'adam', got '" + options.kind + "'");
  }
  if (!(options.lr > 0) || options.beta1 < 0 || options.beta1 >= 1 || options.beta2 < 0 || options.beta2 >= 1 ||
      options.eps < 0 || options.agc < 0 || options.warmup < 0) {
    throw std::invalid_argument("WorldModelOptimizer: need lr > 0, betas in [0, 1), eps, agc, warmup >= 0");
  }
  if (!(options.actor_lr_scale > 0) || !(options.critic_lr_scale > 0)) {
    throw std::invalid_argument("WorldModelOptimizer: actor_lr_scale and critic_lr_scale must be > 0");
  }
  if (lr_scales_.empty()) lr_scales_.assign(params_.size(), 1.0);
  if (lr_scales_.size() != params_.size()) {
    throw std::invalid_argument("WorldModelOptimizer: " + std::to_string(lr_scales_.size()) + " lr scales for " +
                                std::to_string(params_.size()) + " parameter tensors");
  }
  for (double s : lr_scales_) {
    if (!(s > 0)) throw std::invalid_argument("WorldModelOptimizer: every lr scale must be > 0");
  }
  for (const auto& p : params_) {
    m_.push_back(torch::zeros_like(p).detach());
    v_.push_back(torch::zeros_like(p).detach());
  }
}

double WorldModelOptimizer::current_lr() const {
  const double t = static_cast<double>(step_ + 1);
  if (options_.warmup <= 0) return options_.lr;
  return options_.lr * std::min(1.0, t / static_cast<double>(options_.warmup));
}

void WorldModelOptimizer::zero_grad() {
  for (auto& p : params_) {
    if (p.grad().defined()) {
      p.grad().detach_();
      p.grad().zero_();
    }
  }
}

void WorldModelOptimizer::step() {
  torch::NoGradGuard no_grad;
  const double lr = current_lr();
  ++step_;
  const double t = static_cast<double>(step_);
  const double b1 = options_.beta1, b2 = options_.beta2;
  const double c1 = 1.0 - std::pow(b1, t), c2 = 1.0 - std::pow(b2, t);
  for (size_t i = 0; i < params_.size(); ++i) {
    auto& p = params_[i];
    if (!p.grad().defined()) continue;
    auto g = p.grad().detach();
    if (options_.agc > 0) {
      // per-tensor adaptive gradient clipping
      const auto pnorm = torch::clamp_min(p.detach().norm(), options_.agc_pmin);
      const auto gnorm = g.norm();
      const auto denom = torch::clamp_min(gnorm / (options_.agc * pnorm), 1.0);
      g = g / denom;
    }
    auto& m = m_[i];
    auto& v = v_[i];
    v.mul_(b2).addcmul_(g, g, 1.0 - b2);
    if (options_.kind == "laprop") {
      const auto u = g / ((v / c2).sqrt() + options_.eps);
      m.mul_(b1).add_(u, 1.0 - b1);
      p.add_(m / c1, -lr * lr_scales_[i]);
    } else {
      m.mul_(b1).add_(g, 1.0 - b1);
      p.add_((m / c1) / ((v / c2).sqrt() + options_.eps), -lr * lr_scales_[i]);
    }
  }
}

void WorldModelOptimizer::save(torch::serialize::OutputArchive& a, const std::string& prefix) const {
  write_counter(a, prefix + "step", step_);
  write_counter(a, prefix + "count", static_cast<int64_t>(params_.size()));
  for (size_t i = 0; i < params_.size(); ++i) {
    a.write(prefix + "m" + std::to_string(i), m_[i]);
    a.write(prefix + "v" + std::to_string(i), v_[i]);
  }
}

void WorldModelOptimizer::load(torch::serialize::InputArchive& a, const std::string& prefix) {
  if (read_counter(a, prefix + "count") != static_cast<int64_t>(params_.size())) {
    throw std::runtime_error("WorldModelOptimizer::load: the checkpoint holds a different number of parameters");
  }
  step_ = read_counter(a, prefix + "step");
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor m, v;
    a.read(prefix + "m" + std::to_string(i), m);
    a.read(prefix + "v" + std::to_string(i), v);
    if (!m.sizes().equals(m_[i].sizes()) || !v.sizes().equals(v_[i].sizes())) {
      throw std::runtime_error("WorldModelOptimizer::load: moment " + std::to_string(i) + " has the wrong shape");
    }
    m_[i].copy_(m);
    v_[i].copy_(v);
  }
}

}  // namespace lidarad::model::wm
