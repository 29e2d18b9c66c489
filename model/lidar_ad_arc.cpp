#include "model/lidar_ad_arc.h"

namespace lidarad::model {

void ArcOptions::validate() const {
  if (horizon < 1) throw std::invalid_argument("ArcOptions: horizon K must be >= 1, got " + std::to_string(horizon));
  if (!(temperature > 0.0)) throw std::invalid_argument("ArcOptions: temperature must be > 0");
  if (!(loss_scale >= 0.0)) throw std::invalid_argument("ArcOptions: loss_scale must be >= 0");
  if (max_starts < 0) throw std::invalid_argument("ArcOptions: max_starts must be >= 0 (0: all start points)");
}

InfoNceResult info_nce_cosine(const torch::Tensor& queries, const torch::Tensor& keys, double temperature) {
  if (queries.dim() != 2 || keys.dim() != 2 || queries.sizes() != keys.sizes() || queries.size(0) < 1) {
    throw std::invalid_argument("info_nce_cosine: expected queries and keys of the same shape [M, F], M >= 1");
  }
  if (!(temperature > 0.0)) throw std::invalid_argument("info_nce_cosine: temperature must be > 0");
  namespace F = torch::nn::functional;
  const auto q = F::normalize(queries, F::NormalizeFuncOptions().dim(1).eps(1e-8));
  const auto k = F::normalize(keys, F::NormalizeFuncOptions().dim(1).eps(1e-8));
  const auto logits = q.matmul(k.t()) / temperature;
  const auto labels =
      torch::arange(queries.size(0), torch::TensorOptions().dtype(torch::kLong).device(queries.device()));
  InfoNceResult out;
  out.loss = F::cross_entropy(logits, labels);
  {
    torch::NoGradGuard no_grad;
    out.accuracy = (logits.argmax(1) == labels).to(queries.scalar_type()).mean();
  }
  return out;
}

torch::Tensor arc_valid_starts(const torch::Tensor& is_first, int64_t horizon) {
  if (is_first.dim() != 2) throw std::invalid_argument("arc_valid_starts: is_first must be [B, T]");
  const int64_t t = is_first.size(1);
  if (horizon < 1 || t <= horizon) throw std::invalid_argument("arc_valid_starts: need 1 <= K < T");
  const int64_t len = t - horizon;
  const auto first = is_first.to(torch::kBool);
  auto crosses = torch::zeros({is_first.size(0), len}, first.options());
  for (int64_t i = 1; i <= horizon; ++i) crosses = crosses.logical_or(first.slice(1, i, i + len));
  return crosses.logical_not().reshape({-1});
}

}  // namespace lidarad::model
