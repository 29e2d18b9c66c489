// LIDAR-AD's deterministic risk descriptor g_t = Gamma(o_t) (paper eqs. 8-13,
// spec/lidar-ad-method.md "Risk descriptor"), computed from the normalised observation vector.
//
// How every physical quantity is recovered from the observation (spec/metadrive-task.md §1;
// ego = group "ego", nav = group "navigation", lidar = group "lidar" of the ObservationSpec):
//   d_i     [m]    = lidar[i] * lidar_range_m                  (hit fraction, 1 = nothing within range)
//   e_lat   [m]    = (2 * ego[8] - 1) * lateral_half_range_m   (ego[8] = (lat*2/4.5 + 1)/2, so the
//                    half range is 4.5/2 = 2.25 m; the entry is clipped, |e_lat| saturates there;
//                    it is the offset from the centre of the current lane, the best route-error
//                    proxy the observation has)
//   e_head  [rad]  : ego[2] = cos(angle to the lane's right-hand normal)/2 + 0.5 = (-sin e_head)/2 + 0.5,
//                    so sin e_head = 1 - 2 * ego[2]; assuming |e_head| <= pi/2 (driving forwards),
//                    cos e_head = sqrt(1 - sin^2), and (1 - cos e_head)/2 needs no arcsine
//   kappa   [1/m]  : CurvatureSource::kNavigationRadius (default): nav[2 + 5c] = R / (60 + n*w) for a
//                    curved checkpoint road c, 0 when straight, so R = nav * nav_radius_scale_m and
//                    kappa = 1/R (0 when the entry is below straight_threshold);
//                    CurvatureSource::kCheckpointHeading: kappa ~ |dpsi| / ds from the two checkpoint
//                    positions (ego frame, forward/left, each (x/50 + 1)/2): dpsi is the turn between
//                    ego->cp1 and cp1->cp2, ds = |cp2 - cp1| (kappa = 0 when ds < 1 m)
//   v       [km/h] = ego[3] * (obs_max_speed_kmh + 1) - 1, floored at 0 (ego[3] = (v+1)/81, clipped)
//   delta   [-]    = 2 * ego[5] - 1  (steering command applied in the step that produced o_t)
//   a_acc   [-]    = 2 * ego[6] - 1  (throttle/brake command applied in the same step)
#pragma once

#include <string>

#include <torch/torch.h>

#include "core/observation_spec.h"

namespace lidarad::model {

/// Where the route curvature kappa comes from.
enum class CurvatureSource {
  kNavigationRadius,   ///< the bend-radius entry of a navigation checkpoint (MetaDrive nav entry 3)
  kCheckpointHeading,  ///< |heading change| / distance between successive checkpoints (paper's fallback)
};

/// How each block (lidar, nav, ego) is normalised before fusion (eq. 12).
enum class RiskBlockNormalisation {
  kPerSampleMinMax,  ///< (g - min) / (max - min + eps) over the block's elements of one sample;
                     ///< left as is when max - min < skip_range
  kNone,             ///< blocks are used as computed (each already lies in [0, 1])
};

std::string to_string(CurvatureSource s);
std::string to_string(RiskBlockNormalisation n);
/// Parse the names to_string writes; throw std::invalid_argument listing the valid names.
CurvatureSource curvature_source_from_string(const std::string& s);
RiskBlockNormalisation risk_block_normalisation_from_string(const std::string& s);
/// The same for the option reader (core/options_yaml.h).
inline void option_from_string(const std::string& s, CurvatureSource* out) { *out = curvature_source_from_string(s); }
inline void option_from_string(const std::string& s, RiskBlockNormalisation* out) {
  *out = risk_block_normalisation_from_string(s);
}

/// Every constant of the descriptor, with its unit. Defaults are spec/lidar-ad-method.md's, except
/// where the observation forces a choice (v_ref_kmh, e_max_m, nav_radius_scale_m; see docs/lidar-ad.md).
struct RiskOptions {
  double sigma_l_m = 10.0;             ///< LiDAR distance decay sigma_l, m (eq. 9)
  double lidar_range_m = 50.0;         ///< LiDAR range: distance = value * range, m
  double e_max_m = 3.5;                ///< lateral error scale e_max = lane width (MetaDrive default 3.5 m), m
  double lateral_half_range_m = 2.25;  ///< |lat| at which ego[8] reaches 0 or 1 (MAX_LANE_WIDTH 4.5 / 2), m
  double kappa_max_per_m = 1.0 / 15.0; ///< curvature scale kappa_max, 1/m (eq. 10)
  CurvatureSource curvature_source = CurvatureSource::kNavigationRadius;  ///< see file comment
  int curvature_checkpoint = 0;        ///< navigation_radius: whose radius entry (0 = current road, 1 = next)
  double nav_radius_scale_m = 70.5;    ///< navigation_radius: R = entry * scale (60 + 3 lanes * 3.5), m
  double nav_point_range_m = 50.0;     ///< checkpoint_heading: position scale (NAVI_POINT_DIST), m
  double straight_threshold = 1e-6;    ///< navigation_radius: entries at or below this mean straight, -
  double v_ref_kmh = 50.0;             ///< reference speed ("speed limit"); the observation has none, so a
                                       ///< fixed 50 km/h (SUMO's default lane speed), km/h
  double v_max_kmh = 80.0;             ///< speed at which the speed term saturates (task speed cap), km/h
  double obs_max_speed_kmh = 80.0;     ///< max_speed_km_h in ego[3] = (v + 1)/(max + 1), km/h
  double speed_eps_kmh = 1e-6;         ///< epsilon in the speed term's denominator, km/h (eq. 11)
  double delta_max = 1.0;              ///< steering normaliser (commands are already in [-1, 1]), -
  double a_max = 1.0;                  ///< longitudinal-command normaliser, -
  RiskBlockNormalisation block_normalisation = RiskBlockNormalisation::kPerSampleMinMax;  ///< eq. 12
  double norm_eps = 1e-8;              ///< epsilon_g in eq. 12's denominator, -
  double skip_range = 1e-6;            ///< a block with max - min below this is left as is, -
  double w_lidar = 1.0 / 3.0;          ///< block weights lambda_l, lambda_n, lambda_e (sum 1, eq. 13)
  double w_nav = 1.0 / 3.0;
  double w_ego = 1.0 / 3.0;

  /// Throws std::invalid_argument naming the first field out of range (scales must be positive,
  /// weights non-negative with sum 1 within 1e-6, curvature_checkpoint 0 or 1).
  void validate() const;

  /// The field list (core/options_yaml.h; YAML layout in lidar_ad_options.h).
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("sigma_l_m", o.sigma_l_m);
    v("lidar_range_m", o.lidar_range_m);
    v("e_max_m", o.e_max_m);
    v("lateral_half_range_m", o.lateral_half_range_m);
    v("kappa_max_per_m", o.kappa_max_per_m);
    v("curvature_source", o.curvature_source);
    v("curvature_checkpoint", o.curvature_checkpoint);
    v("nav_radius_scale_m", o.nav_radius_scale_m);
    v("nav_point_range_m", o.nav_point_range_m);
    v("straight_threshold", o.straight_threshold);
    v("v_ref_kmh", o.v_ref_kmh);
    v("v_max_kmh", o.v_max_kmh);
    v("obs_max_speed_kmh", o.obs_max_speed_kmh);
    v("speed_eps_kmh", o.speed_eps_kmh);
    v("delta_max", o.delta_max);
    v("a_max", o.a_max);
    v("block_normalisation", o.block_normalisation);
    v("norm_eps", o.norm_eps);
    v("skip_range", o.skip_range);
    v("w_lidar", o.w_lidar);
    v("w_nav", o.w_nav);
    v("w_ego", o.w_ego);
  }
};

/// The physical quantities the descriptor is built from, recovered from the observation.
/// Every field has the observation's leading shape [...] (the last dimension removed).
struct RiskQuantities {
  torch::Tensor lidar_distance_m;  ///< beam distances d_i, m, [..., N_l]
  torch::Tensor e_lat_m;           ///< signed lateral offset from the lane centre (right positive), m
  torch::Tensor cos_e_head;        ///< cosine of the heading error, -
  torch::Tensor kappa_per_m;       ///< |route curvature|, 1/m
  torch::Tensor speed_kmh;         ///< ego speed, km/h
  torch::Tensor steer;             ///< last executed steering command delta, [-1, 1]
  torch::Tensor acc;               ///< last executed longitudinal command a_acc, [-1, 1]
};

/// The descriptor and its blocks.
struct RiskDescriptorOutput {
  torch::Tensor lidar_raw;  ///< exp(-d_i / sigma_l), [..., N_l] (eq. 9, before eq. 12)
  torch::Tensor nav_raw;    ///< [lat, head, curvature] terms in [0, 1], [..., 3] (eq. 10)
  torch::Tensor ego_raw;    ///< [overspeed, |delta|, |a_acc|] terms in [0, 1], [..., 3] (eq. 11)
  torch::Tensor g;          ///< [w_l * norm(lidar); w_n * norm(nav); w_e * norm(ego)], [..., N_l + 6]
};

/// Computes g_t from observation tensors laid out by an ObservationSpec.
///
/// The spec needs groups "ego" (9 entries), "navigation" (10 entries) and "lidar" (any size).
/// Pure function of its input: no parameters, no gradient (the result is computed under
/// NoGradGuard and is a constant to the learner), so replay, acting and imagination starts see the
/// same descriptor for the same observation.
class RiskDescriptor {
 public:
  /// Throws std::invalid_argument for invalid options or a spec without the three groups.
  RiskDescriptor(const ObservationSpec& spec, const RiskOptions& options);

  /// obs [..., spec.dim()] (float) -> descriptor; throws std::invalid_argument on a wrong last dim.
  RiskDescriptorOutput compute(const torch::Tensor& obs) const;

  /// The physical quantities of obs [..., spec.dim()], as documented at the top of this header.
  RiskQuantities quantities(const torch::Tensor& obs) const;

  /// Length of g: N_l + 6.
  int64_t dim() const { return lidar_.size + 6; }

  const RiskOptions& options() const { return options_; }

 private:
  void check_obs(const torch::Tensor& obs) const;

  int obs_dim_;
  ObservationGroup ego_;
  ObservationGroup nav_;
  ObservationGroup lidar_;
  RiskOptions options_;
};

/// Min-max normalises the last dimension of `block` per sample: (x - min)/(max - min + eps), rows
/// whose max - min < skip_range are returned unchanged (eq. 12 with the spec's skip rule).
torch::Tensor risk_minmax_normalise(const torch::Tensor& block, double eps, double skip_range);

}  // namespace lidarad::model
