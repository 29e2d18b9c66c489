#include "model/lidar_ad_layers.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace lidarad::model {

torch::Tensor lidar_ad_symlog(const torch::Tensor& x) { return torch::sign(x) * torch::log1p(torch::abs(x)); }

void lidar_ad_init_linear(torch::nn::Linear& layer, double outscale) {
  torch::NoGradGuard no_grad;
  const int64_t fan_in = layer->weight.size(1);
  const double std = 1.1368 * std::sqrt(1.0 / static_cast<double>(fan_in)) * outscale;
  // truncated normal in [-2, 2]: resample the entries that fall outside
  auto w = torch::randn_like(layer->weight);
  for (int i = 0; i < 8; ++i) {
    const auto outside = w.abs() > 2.0;
    if (!outside.any().item<bool>()) break;
    w = torch::where(outside, torch::randn_like(w), w);
  }
  layer->weight.copy_(w.clamp(-2.0, 2.0) * std);
  if (layer->bias.defined()) layer->bias.zero_();
}

LidarAdRmsNormImpl::LidarAdRmsNormImpl(int64_t dim, double eps) : eps_(eps) {
  if (dim <= 0) throw std::invalid_argument("LidarAdRmsNorm: dim must be positive, got " + std::to_string(dim));
  scale_ = register_parameter("scale", torch::ones({dim}));
}

torch::Tensor LidarAdRmsNormImpl::forward(const torch::Tensor& x) {
  const auto ms = x.pow(2).mean(-1, /*keepdim=*/true);
  return x * torch::rsqrt(ms + eps_) * scale_;
}

LidarAdMlpImpl::LidarAdMlpImpl(int64_t in_dim, int64_t units, int layers) : out_dim_(in_dim) {
  if (in_dim <= 0 || units <= 0 || layers < 0) {
    throw std::invalid_argument("LidarAdMlp: expected in_dim > 0, units > 0, layers >= 0; got in_dim=" +
                                std::to_string(in_dim) + " units=" + std::to_string(units) +
                                " layers=" + std::to_string(layers));
  }
  linears_ = register_module("linears", torch::nn::ModuleList());
  norms_ = register_module("norms", torch::nn::ModuleList());
  int64_t d = in_dim;
  for (int i = 0; i < layers; ++i) {
    auto linear = torch::nn::Linear(torch::nn::LinearOptions(d, units).bias(false));
    lidar_ad_init_linear(linear);
    linears_->push_back(linear);
    norms_->push_back(LidarAdRmsNorm(units));
    d = units;
  }
  out_dim_ = d;
}

torch::Tensor LidarAdMlpImpl::forward(torch::Tensor x) {
  for (size_t i = 0; i < linears_->size(); ++i) {
    x = linears_[i]->as<torch::nn::Linear>()->forward(x);
    x = torch::silu(norms_[i]->as<LidarAdRmsNorm>()->forward(x));
  }
  return x;
}

}  // namespace lidarad::model
