#include "model/lidar_ad_risk.h"

#include <cmath>
#include <stdexcept>

namespace lidarad::model {
namespace {

// entries of the "ego" group (spec/metadrive-task.md §1)
constexpr int64_t kEgoHeading = 2;
constexpr int64_t kEgoSpeed = 3;
constexpr int64_t kEgoSteerAction = 5;
constexpr int64_t kEgoThrottleAction = 6;
constexpr int64_t kEgoLateral = 8;
// entries of one navigation checkpoint (5 per checkpoint)
constexpr int64_t kNavPerCheckpoint = 5;
constexpr int64_t kNavForward = 0;
constexpr int64_t kNavSide = 1;
constexpr int64_t kNavRadius = 2;

void require_positive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("RiskOptions: ") + name + " must be a positive finite number, got " +
                                std::to_string(value));
  }
}

void require_non_negative(double value, const char* name) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("RiskOptions: ") + name + " must be a finite number >= 0, got " +
                                std::to_string(value));
  }
}

// entry `i` of the last dimension, keeping the leading shape
torch::Tensor entry(const torch::Tensor& x, int64_t i) { return x.select(-1, i); }

}  // namespace

std::string to_string(CurvatureSource s) {
  switch (s) {
    case CurvatureSource::kNavigationRadius: return "navigation_radius";
    case CurvatureSource::kCheckpointHeading: return "checkpoint_heading";
  }
  return "?";
}

std::string to_string(RiskBlockNormalisation n) {
  switch (n) {
    case RiskBlockNormalisation::kPerSampleMinMax: return "per_sample_minmax";
    case RiskBlockNormalisation::kNone: return "none";
  }
  return "?";
}

CurvatureSource curvature_source_from_string(const std::string& s) {
  if (s == "navigation_radius") return CurvatureSource::kNavigationRadius;
  if (s == "checkpoint_heading") return CurvatureSource::kCheckpointHeading;
  throw std::invalid_argument("curvature_source: expected 'navigation_radius' or 'checkpoint_heading', got '" + s +
                              "'");
}

RiskBlockNormalisation risk_block_normalisation_from_string(const std::string& s) {
  if (s == "per_sample_minmax") return RiskBlockNormalisation::kPerSampleMinMax;
  if (s == "none") return RiskBlockNormalisation::kNone;
  throw std::invalid_argument("block_normalisation: expected 'per_sample_minmax' or 'none', got '" + s + "'");
}

void RiskOptions::validate() const {
  require_positive(sigma_l_m, "sigma_l_m");
  require_positive(lidar_range_m, "lidar_range_m");
  require_positive(e_max_m, "e_max_m");
  require_positive(lateral_half_range_m, "lateral_half_range_m");
  require_positive(kappa_max_per_m, "kappa_max_per_m");
  require_positive(nav_radius_scale_m, "nav_radius_scale_m");
  require_positive(nav_point_range_m, "nav_point_range_m");
  require_non_negative(straight_threshold, "straight_threshold");
  require_non_negative(v_ref_kmh, "v_ref_kmh");
  require_positive(v_max_kmh, "v_max_kmh");
  require_positive(obs_max_speed_kmh, "obs_max_speed_kmh");
  require_positive(speed_eps_kmh, "speed_eps_kmh");
  require_positive(delta_max, "delta_max");
  require_positive(a_max, "a_max");
  require_non_negative(norm_eps, "norm_eps");
  require_non_negative(skip_range, "skip_range");
  require_non_negative(w_lidar, "w_lidar");
  require_non_negative(w_nav, "w_nav");
  require_non_negative(w_ego, "w_ego");
  if (v_max_kmh < v_ref_kmh) {
    throw std::invalid_argument("RiskOptions: v_max_kmh (" + std::to_string(v_max_kmh) + ") must be >= v_ref_kmh (" +
                                std::to_string(v_ref_kmh) + ")");
  }
  if (std::abs(w_lidar + w_nav + w_ego - 1.0) > 1e-6) {
    throw std::invalid_argument("RiskOptions: w_lidar + w_nav + w_ego must be 1 (eq. 13), got " +
                                std::to_string(w_lidar + w_nav + w_ego));
  }
  if (curvature_checkpoint != 0 && curvature_checkpoint != 1) {
    throw std::invalid_argument("RiskOptions: curvature_checkpoint must be 0 or 1, got " +
                                std::to_string(curvature_checkpoint));
  }
}

torch::Tensor risk_minmax_normalise(const torch::Tensor& block, double eps, double skip_range) {
  const auto lo = std::get<0>(block.min(-1, /*keepdim=*/true));
  const auto hi = std::get<0>(block.max(-1, /*keepdim=*/true));
  const auto range = hi - lo;
  const auto normalised = (block - lo) / (range + eps);
  return torch::where(range < skip_range, block, normalised);
}

RiskDescriptor::RiskDescriptor(const ObservationSpec& spec, const RiskOptions& options)
    : obs_dim_(spec.dim()), options_(options) {
  options_.validate();
  for (const char* name : {"ego", "navigation", "lidar"}) {
    if (!spec.has_group(name)) {
      throw std::invalid_argument(std::string("RiskDescriptor: the observation spec needs a group named '") + name +
                                  "'");
    }
  }
  ego_ = spec.group("ego");
  nav_ = spec.group("navigation");
  lidar_ = spec.group("lidar");
  if (ego_.size != ObservationSpec::kEgoDim) {
    throw std::invalid_argument("RiskDescriptor: group 'ego' must have " + std::to_string(ObservationSpec::kEgoDim) +
                                " entries (MetaDrive order), got " + std::to_string(ego_.size));
  }
  if (nav_.size != ObservationSpec::kNavigationDim) {
    throw std::invalid_argument("RiskDescriptor: group 'navigation' must have " +
                                std::to_string(ObservationSpec::kNavigationDim) + " entries (2 checkpoints x 5), got " +
                                std::to_string(nav_.size));
  }
  if (lidar_.size <= 0) throw std::invalid_argument("RiskDescriptor: group 'lidar' must not be empty");
}

void RiskDescriptor::check_obs(const torch::Tensor& obs) const {
  if (!obs.defined() || obs.dim() < 1 || obs.size(-1) != obs_dim_) {
    throw std::invalid_argument("RiskDescriptor: expected an observation tensor [..., " + std::to_string(obs_dim_) +
                                "], got " + (obs.defined() ? std::to_string(obs.dim()) + "-d tensor with last dim " +
                                                                 std::to_string(obs.dim() ? obs.size(-1) : 0)
                                                           : std::string("an undefined tensor")));
  }
}

RiskQuantities RiskDescriptor::quantities(const torch::Tensor& obs_in) const {
  check_obs(obs_in);
  torch::NoGradGuard no_grad;
  const auto obs = obs_in.to(torch::kFloat);
  const auto ego = obs.narrow(-1, ego_.offset, ego_.size);
  const auto nav = obs.narrow(-1, nav_.offset, nav_.size);
  const auto lidar = obs.narrow(-1, lidar_.offset, lidar_.size);
  const RiskOptions& o = options_;

  RiskQuantities q;
  q.lidar_distance_m = lidar.clamp(0.0, 1.0) * o.lidar_range_m;
  q.e_lat_m = (2.0 * entry(ego, kEgoLateral) - 1.0) * o.lateral_half_range_m;
  // ego[2] = -sin(e_head)/2 + 0.5; |e_head| <= pi/2 gives cos = +sqrt(1 - sin^2)
  const auto sin_head = (1.0 - 2.0 * entry(ego, kEgoHeading)).clamp(-1.0, 1.0);
  q.cos_e_head = torch::sqrt((1.0 - sin_head * sin_head).clamp_min(0.0));
  q.speed_kmh = (entry(ego, kEgoSpeed) * (o.obs_max_speed_kmh + 1.0) - 1.0).clamp_min(0.0);
  q.steer = 2.0 * entry(ego, kEgoSteerAction) - 1.0;
  q.acc = 2.0 * entry(ego, kEgoThrottleAction) - 1.0;

  if (o.curvature_source == CurvatureSource::kNavigationRadius) {
    const auto radius_entry = entry(nav, kNavPerCheckpoint * o.curvature_checkpoint + kNavRadius);
    const auto radius_m = radius_entry * o.nav_radius_scale_m;
    const auto curved = radius_entry > o.straight_threshold;
    q.kappa_per_m = torch::where(curved, 1.0 / radius_m.clamp_min(1e-6), torch::zeros_like(radius_m));
  } else {
    // checkpoint positions in the ego frame (forward, left), m
    const auto pos = [&](int64_t c, int64_t k) {
      return (2.0 * entry(nav, kNavPerCheckpoint * c + k) - 1.0) * o.nav_point_range_m;
    };
    const auto x1 = pos(0, kNavForward), y1 = pos(0, kNavSide);
    const auto x2 = pos(1, kNavForward), y2 = pos(1, kNavSide);
    const auto psi1 = torch::atan2(y1, x1);
    const auto psi2 = torch::atan2(y2 - y1, x2 - x1);
    const auto dpsi = torch::atan2(torch::sin(psi2 - psi1), torch::cos(psi2 - psi1));
    const auto ds = torch::sqrt((x2 - x1).pow(2) + (y2 - y1).pow(2));
    q.kappa_per_m = torch::where(ds >= 1.0, dpsi.abs() / ds.clamp_min(1.0), torch::zeros_like(ds));
  }
  return q;
}

RiskDescriptorOutput RiskDescriptor::compute(const torch::Tensor& obs) const {
  const RiskQuantities q = quantities(obs);
  torch::NoGradGuard no_grad;
  const RiskOptions& o = options_;

  RiskDescriptorOutput out;
  out.lidar_raw = torch::exp(-q.lidar_distance_m / o.sigma_l_m);
  out.nav_raw = torch::stack({(q.e_lat_m.abs() / o.e_max_m).clamp_max(1.0), (1.0 - q.cos_e_head) / 2.0,
                              (q.kappa_per_m.abs() / o.kappa_max_per_m).clamp_max(1.0)},
                             -1);
  const auto overspeed = (q.speed_kmh - o.v_ref_kmh).clamp_min(0.0) / (o.v_max_kmh - o.v_ref_kmh + o.speed_eps_kmh);
  out.ego_raw = torch::stack({overspeed.clamp_max(1.0), q.steer.abs() / o.delta_max, q.acc.abs() / o.a_max}, -1);

  auto norm = [&](const torch::Tensor& b) {
    return o.block_normalisation == RiskBlockNormalisation::kPerSampleMinMax
               ? risk_minmax_normalise(b, o.norm_eps, o.skip_range)
               : b;
  };
  out.g = torch::cat({o.w_lidar * norm(out.lidar_raw), o.w_nav * norm(out.nav_raw), o.w_ego * norm(out.ego_raw)}, -1);
  return out;
}

}  // namespace lidarad::model
