#include "model/obs_norm.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "model/checkpoint.h"

namespace lidarad::model {

ObservationNormaliser::ObservationNormaliser(int64_t dim, int64_t freeze_after, double min_std)
    : dim_(dim), freeze_after_(freeze_after), min_std_(min_std), mean_(static_cast<size_t>(dim), 0.0),
      m2_(static_cast<size_t>(dim), 0.0) {
  if (dim <= 0 || freeze_after < 0 || !(min_std > 0.0)) {
    throw std::invalid_argument("ObservationNormaliser: needs dim > 0, freeze_after >= 0 and min_std > 0");
  }
}

void ObservationNormaliser::observe(const std::vector<float>& obs) {
  if (static_cast<int64_t>(obs.size()) != dim_) {
    throw std::invalid_argument("ObservationNormaliser: expected " + std::to_string(dim_) + " values, got " +
                                std::to_string(obs.size()));
  }
  if (frozen()) return;
  ++count_;
  const double n = static_cast<double>(count_);
  for (size_t i = 0; i < obs.size(); ++i) {
    const double d = obs[i] - mean_[i];
    mean_[i] += d / n;
    m2_[i] += d * (obs[i] - mean_[i]);
  }
  dirty_ = true;
}

std::vector<double> ObservationNormaliser::divisor() const {
  std::vector<double> out(static_cast<size_t>(dim_), 1.0);
  if (count_ < 2) return out;
  for (size_t i = 0; i < out.size(); ++i) out[i] = std::max(std::sqrt(m2_[i] / static_cast<double>(count_)), min_std_);
  return out;
}

torch::Tensor ObservationNormaliser::apply(const torch::Tensor& obs) {
  if (count_ < 2) return obs;
  if (dirty_ || !shift_.defined() || shift_.device() != obs.device()) {
    const auto div = divisor();
    std::vector<float> shift(mean_.begin(), mean_.end()), scale(div.size());
    for (size_t i = 0; i < div.size(); ++i) scale[i] = static_cast<float>(1.0 / div[i]);
    shift_ = torch::tensor(shift).to(obs.device());
    scale_ = torch::tensor(scale).to(obs.device());
    dirty_ = false;
  }
  return (obs - shift_) * scale_;
}

void ObservationNormaliser::save(torch::serialize::OutputArchive& archive, const std::string& prefix) const {
  write_counter(archive, prefix + "count", count_);
  archive.write(prefix + "mean", torch::tensor(mean_, torch::kFloat64));
  archive.write(prefix + "m2", torch::tensor(m2_, torch::kFloat64));
}

void ObservationNormaliser::load(torch::serialize::InputArchive& archive, const std::string& prefix) {
  torch::Tensor mean, m2;
  archive.read(prefix + "mean", mean);
  archive.read(prefix + "m2", m2);
  if (mean.numel() != dim_ || m2.numel() != dim_) {
    throw std::runtime_error("ObservationNormaliser: stored statistics have " + std::to_string(mean.numel()) +
                             " entries, expected " + std::to_string(dim_));
  }
  count_ = read_counter(archive, prefix + "count");
  mean = mean.to(torch::kFloat64).contiguous();
  m2 = m2.to(torch::kFloat64).contiguous();
  mean_.assign(mean.data_ptr<double>(), mean.data_ptr<double>() + dim_);
  m2_.assign(m2.data_ptr<double>(), m2.data_ptr<double>() + dim_);
  dirty_ = true;
}

}  // namespace lidarad::model
