#include "model/lidar_ad_dlir.h"

#include <stdexcept>

namespace lidarad::model {
namespace {

void require_at_least(int value, int low, const char* name) {
  if (value < low) {
    throw std::invalid_argument(std::string("DlirOptions: ") + name + " must be >= " + std::to_string(low) +
                                ", got " + std::to_string(value));
  }
}

torch::Tensor flatten_rows(const torch::Tensor& x) { return x.reshape({-1, x.size(-1)}); }

}  // namespace

void DlirOptions::validate() const {
  require_at_least(units, 0, "units");
  require_at_least(encoder_layers, 1, "encoder_layers");
  require_at_least(interaction_layers, 0, "interaction_layers");
  require_at_least(fuse_layers, 0, "fuse_layers");
  require_at_least(proj_dim, 0, "proj_dim");
  if (!(lambda_off >= 0.0)) throw std::invalid_argument("DlirOptions: lambda_off must be >= 0");
  if (!(loss_scale >= 0.0)) throw std::invalid_argument("DlirOptions: loss_scale must be >= 0");
  if (!(std_eps > 0.0)) throw std::invalid_argument("DlirOptions: std_eps must be > 0");
}

DlirOptions DlirOptions::resolved(int64_t default_units) const {
  DlirOptions o = *this;
  if (o.units == 0) o.units = static_cast<int>(default_units);
  return o;
}

DlirEncoderImpl::DlirEncoderImpl(const ObservationSpec& spec, const DlirOptions& options,
                                 const RiskOptions& risk_options)
    : obs_dim_(spec.dim()), options_(options), risk_(spec, risk_options) {
  options_.validate();
  if (options_.units < 1) {
    throw std::invalid_argument("DlirEncoder: options.units must be > 0 (use DlirOptions::resolved)");
  }
  ego_ = spec.group("ego");
  nav_ = spec.group("navigation");
  lidar_ = spec.group("lidar");
  const int64_t e = options_.units;
  enc_ego_ = register_module("enc_ego", wm::MLP(ego_.size, e, options_.encoder_layers));
  enc_nav_ = register_module("enc_nav", wm::MLP(nav_.size, e, options_.encoder_layers));
  enc_lidar_ = register_module("enc_lidar", wm::MLP(lidar_.size, e, options_.encoder_layers));
  enc_risk_ = register_module("enc_risk", wm::MLP(risk_.dim(), e, options_.encoder_layers));
  pair_proj_ = register_module("pair_proj", torch::nn::ModuleList());
  pair_psi_ = register_module("pair_psi", torch::nn::ModuleList());
  int64_t interaction_dim = e;
  for (int p = 0; p < 3; ++p) {
    auto w = torch::nn::Linear(torch::nn::LinearOptions(e, e).bias(false));
    wm::init_linear_(w);
    pair_proj_->push_back(w);
    auto psi = wm::MLP(e, e, options_.interaction_layers);
    interaction_dim = psi->out_dim();
    pair_psi_->push_back(psi);
  }
  gate_ = torch::nn::Linear(torch::nn::LinearOptions(4 * e, 3).bias(true));
  wm::init_linear_(gate_);
  register_module("gate", gate_);
  fuse_ = register_module("fuse", wm::MLP(4 * e + 3 * interaction_dim, e, options_.fuse_layers));
  out_dim_ = fuse_->out_dim();
}

DlirOutput DlirEncoderImpl::forward(const torch::Tensor& obs_in, const torch::Tensor& raw) {
  if (!obs_in.defined() || obs_in.dim() < 1 || obs_in.size(-1) != obs_dim_) {
    throw std::invalid_argument("DlirEncoder: expected an observation tensor [..., " + std::to_string(obs_dim_) + "]");
  }
  const auto obs = obs_in.to(torch::kFloat);
  DlirOutput out;
  out.risk = risk_.compute(raw.defined() ? raw.to(torch::kFloat) : obs).g;
  out.e_ego = enc_ego_->forward(wm::symlog(obs.narrow(-1, ego_.offset, ego_.size)));
  out.e_nav = enc_nav_->forward(wm::symlog(obs.narrow(-1, nav_.offset, nav_.size)));
  out.e_lidar = enc_lidar_->forward(wm::symlog(obs.narrow(-1, lidar_.offset, lidar_.size)));
  out.e_risk = enc_risk_->forward(wm::symlog(out.risk));

  const auto context = torch::cat({out.e_ego, out.e_nav, out.e_lidar, out.e_risk}, -1);
  out.gates = torch::sigmoid(gate_->forward(context));

  struct Pair {
    const char* first;
    const char* second;
    const torch::Tensor* m;
    const torch::Tensor* n;
  };
  const Pair pairs[3] = {{"ego", "navigation", &out.e_ego, &out.e_nav},
                         {"ego", "lidar", &out.e_ego, &out.e_lidar},
                         {"navigation", "lidar", &out.e_nav, &out.e_lidar}};
  std::vector<torch::Tensor> fused = {out.e_ego, out.e_nav, out.e_lidar, out.e_risk};
  for (int p = 0; p < 3; ++p) {
    const auto projected = pair_proj_[p]->as<torch::nn::Linear>()->forward(*pairs[p].n);
    const auto feature = pair_psi_[p]->as<wm::MLPImpl>()->forward(*pairs[p].m * projected);
    const auto gate = out.gates.narrow(-1, p, 1);
    out.interactions.push_back(DlirInteraction{pairs[p].first, pairs[p].second, feature, gate});
    fused.push_back(gate * feature);
  }
  out.e_dlir = fuse_->forward(torch::cat(fused, -1));
  return out;
}

torch::Tensor standardise_columns(const torch::Tensor& x, double eps) {
  const auto mean = x.mean(0, /*keepdim=*/true);
  const auto std = x.std(0, /*unbiased=*/true, /*keepdim=*/true);
  return (x - mean) / (std + eps);
}

DlirLossTerms dlir_loss(const torch::Tensor& y, const torch::Tensor& v, const torch::Tensor& omega,
                        double lambda_off, double eps) {
  if (y.dim() != 2 || v.dim() != 2 || y.sizes() != v.sizes()) {
    throw std::invalid_argument("dlir_loss: expected two views of the same shape [N, D]");
  }
  if (y.size(0) < 2) throw std::invalid_argument("dlir_loss: needs N >= 2 rows to standardise columns");
  if (omega.dim() != 1 || omega.size(0) != y.size(1)) {
    throw std::invalid_argument("dlir_loss: omega must have shape [D] = [" + std::to_string(y.size(1)) + "]");
  }
  const auto n = static_cast<double>(y.size(0));
  const auto c = standardise_columns(y, eps).t().matmul(standardise_columns(v, eps)) / n;
  const auto diag = c.diagonal();
  const auto eye = torch::eye(c.size(0), c.options());
  const auto pair_weight = torch::sqrt(omega.unsqueeze(1) * omega.unsqueeze(0));

  DlirLossTerms terms;
  terms.cross_correlation = c;
  terms.on_diagonal = (omega * (1.0 - diag).pow(2)).sum();
  terms.off_diagonal = (pair_weight * c.pow(2) * (1.0 - eye)).sum();
  terms.loss = terms.on_diagonal + lambda_off * terms.off_diagonal;
  return terms;
}

torch::Tensor normalise_risk_weights(const torch::Tensor& positive) {
  const auto mean_rows = flatten_rows(positive).mean(0);
  return mean_rows / mean_rows.mean();
}

DlirLossImpl::DlirLossImpl(int64_t feat_dim, int64_t embed_dim, int64_t risk_dim, const DlirOptions& options)
    : options_(options) {
  options_.validate();
  if (feat_dim <= 0 || embed_dim <= 0 || risk_dim <= 0) {
    throw std::invalid_argument("DlirLoss: feat_dim, embed_dim and risk_dim must be positive");
  }
  const int64_t proj = options_.proj_dim > 0 ? options_.proj_dim : embed_dim;
  proj_state_ = torch::nn::Linear(torch::nn::LinearOptions(feat_dim, proj).bias(false));
  proj_embedding_ = torch::nn::Linear(torch::nn::LinearOptions(embed_dim, proj).bias(false));
  weight_head_ = torch::nn::Linear(torch::nn::LinearOptions(risk_dim, proj).bias(true));
  wm::init_linear_(proj_state_);
  wm::init_linear_(proj_embedding_);
  wm::init_linear_(weight_head_);
  register_module("proj_state", proj_state_);
  register_module("proj_embedding", proj_embedding_);
  register_module("weight_head", weight_head_);
}

DlirLossOutput DlirLossImpl::forward(const torch::Tensor& feat, const torch::Tensor& e_dlir,
                                     const torch::Tensor& e_risk) {
  const auto f = flatten_rows(feat);
  const auto e = flatten_rows(options_.detach_embedding ? e_dlir.detach() : e_dlir);
  const auto r = flatten_rows(e_risk);
  if (f.size(0) != e.size(0) || f.size(0) != r.size(0)) {
    throw std::invalid_argument("DlirLoss: feat, e_dlir and e_risk must have the same number of rows (B*T)");
  }
  DlirLossOutput out;
  out.omega = normalise_risk_weights(torch::softplus(weight_head_->forward(r)));
  const auto omega = options_.detach_weights ? out.omega.detach() : out.omega;
  out.terms = dlir_loss(proj_state_->forward(f), proj_embedding_->forward(e), omega, options_.lambda_off,
                        options_.std_eps);
  return out;
}

}  // namespace lidarad::model
