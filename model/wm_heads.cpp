#include "model/wm_heads.h"

#include <algorithm>
#include <stdexcept>

namespace lidarad::model::wm {

torch::Tensor AbsoluteActions::context(const torch::Tensor& prev_action) const {
  return prev_action.new_zeros({prev_action.size(0), 0});
}

ComposedAction AbsoluteActions::compose(const torch::Tensor& sample, const torch::Tensor&) const {
  return {sample, torch::zeros_like(sample)};
}

MlpHeadImpl::MlpHeadImpl(int64_t in_dim, int64_t units, int layers, int64_t out_dim, double outscale) {
  trunk_ = register_module("trunk", MLP(in_dim, units, layers));
  out_ = register_module("out", torch::nn::Linear(trunk_->out_dim(), out_dim));
  init_linear_(out_, outscale);
  if (outscale == 0.0) {
    torch::NoGradGuard no_grad;
    out_->weight.zero_();
  }
}

torch::Tensor MlpHeadImpl::forward(const torch::Tensor& x) { return linear(out_, trunk_(x)); }

MlpEncoder::MlpEncoder(int64_t obs_dim, int64_t units, int layers) {
  if (layers < 1) throw std::invalid_argument("MlpEncoder: layers must be >= 1");
  mlp_ = register_module("mlp", MLP(obs_dim, units, layers));
  embed_dim_ = mlp_->out_dim();
}

EncoderOutput MlpEncoder::encode(const torch::Tensor& obs) { return {mlp_(symlog(obs)), {}}; }

DecoderLoss::DecoderLoss(int64_t feat_dim, int64_t obs_dim, int64_t units, int layers, double scale)
    : scale_(scale) {
  head_ = register_module("head", MlpHead(feat_dim, units, layers, obs_dim, 1.0));
}

torch::Tensor DecoderLoss::predict(const torch::Tensor& feat) { return head_(feat); }

std::vector<LossTerm> DecoderLoss::compute(const RepresentationLossInput& in) {
  const auto err = (predict(in.post_feat) - symlog(in.obs).detach()).pow(2).sum(-1);
  return {{"wm/rec", err.mean(), scale_}};
}

torch::Tensor barlow_loss(const torch::Tensor& x1, const torch::Tensor& x2, double lambda_off) {
  if (x1.dim() != 2 || !x1.sizes().equals(x2.sizes()) || x1.size(0) < 2) {
    throw std::invalid_argument("barlow_loss: expected two [N, E] tensors of the same shape with N >= 2");
  }
  const auto n = static_cast<double>(x1.size(0));
  const auto z1 = (x1 - x1.mean(0)) / (x1.std(0, true) + 1e-8);
  const auto z2 = (x2 - x2.mean(0)) / (x2.std(0, true) + 1e-8);
  const auto c = torch::matmul(z1.t(), z2) / n;  // [E, E]
  const auto diag = torch::diagonal(c);
  const auto on = (diag - 1.0).pow(2).sum();
  const auto off = c.pow(2).sum() - diag.pow(2).sum();
  return on + lambda_off * off;
}

BarlowLoss::BarlowLoss(int64_t feat_dim, int64_t embed_dim, double lambda_off, double scale)
    : lambda_off_(lambda_off), scale_(scale) {
  projector_ = register_module("projector", torch::nn::Linear(torch::nn::LinearOptions(feat_dim, embed_dim).bias(false)));
  init_linear_(projector_);
}

std::vector<LossTerm> BarlowLoss::compute(const RepresentationLossInput& in) {
  const auto x1 = projector_(in.post_feat);
  const auto x2 = in.encoder->embed.detach();
  return {{"wm/barlow", barlow_loss(x1, x2, lambda_off_), scale_}};
}

ReturnNormaliser::ReturnNormaliser(double rate, double low_q, double high_q)
    : rate_(rate), low_q_(low_q), high_q_(high_q) {}

void ReturnNormaliser::update(const torch::Tensor& returns) {
  torch::NoGradGuard no_grad;
  const auto flat = returns.detach().flatten().to(torch::kFloat32).cpu();
  const auto q = torch::quantile(flat, torch::tensor({low_q_, high_q_}, torch::kFloat32));
  const double lo = q[0].item<double>(), hi = q[1].item<double>();
  lo_ = (1.0 - rate_) * lo_ + rate_ * lo;
  hi_ = (1.0 - rate_) * hi_ + rate_ * hi;
}

double ReturnNormaliser::scale() const { return std::max(1.0, hi_ - lo_); }

void ReturnNormaliser::save(torch::serialize::OutputArchive& a, const std::string& p) const {
  a.write(p + "lohi", torch::tensor({lo_, hi_}, torch::kFloat64));
}

void ReturnNormaliser::load(torch::serialize::InputArchive& a, const std::string& p) {
  torch::Tensor t;
  a.read(p + "lohi", t);
  lo_ = t[0].item<double>();
  hi_ = t[1].item<double>();
}

}  // namespace lidarad::model::wm
