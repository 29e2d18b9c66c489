// Every LIDAR-AD option in one place, its YAML form, and the named method table (the full model
// and its four ablations, spec/lidar-ad-method.md "Methods and ablations").
//
// YAML layout (every key optional; a missing key keeps its default; an unknown key is an error):
//   risk: {sigma_l_m: 10, ...}     -> RiskOptions   (model/lidar_ad_risk.h)
//   dlir: {units: 256, ...}        -> DlirOptions   (model/lidar_ad_dlir.h)
//   rawm: {eps: 1.0e-4, ...}       -> RawmOptions   (model/lidar_ad_rawm.h)
//   arc:  {horizon: 10, ...}       -> ArcOptions    (model/lidar_ad_arc.h)
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "model/lidar_ad_arc.h"
#include "model/lidar_ad_dlir.h"
#include "model/lidar_ad_rawm.h"
#include "model/lidar_ad_risk.h"

namespace lidarad::model {

/// All LIDAR-AD constants; each sub-struct documents its defaults.
struct LidarAdOptions {
  RiskOptions risk;  ///< risk descriptor g_t (eqs. 8-13)
  DlirOptions dlir;  ///< DLIR encoder and loss (eqs. 14-20)
  RawmOptions rawm;  ///< residual actor and action embedding (eqs. 21-31)
  ArcOptions arc;    ///< ARC-CL (eqs. 35-38)

  /// The field list (core/options_yaml.h): one nested map per part.
  template <class Self, class Visitor>
  static void fields(Self& o, Visitor& v) {
    v("risk", o.risk);
    v("dlir", o.dlir);
    v("rawm", o.rawm);
    v("arc", o.arc);
  }

  /// Validates every sub-struct; throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Reads options from a YAML map (layout above). Throws std::invalid_argument for a non-map, an
/// unknown key (the message lists the known ones) or a value of the wrong type; validates the result.
LidarAdOptions lidar_ad_options_from_yaml(const YAML::Node& node);
/// Same, from YAML text.
LidarAdOptions lidar_ad_options_from_yaml_string(const std::string& text);
/// Writes every field (defaults included) as YAML text that lidar_ad_options_from_yaml_string reads back.
std::string lidar_ad_options_to_yaml_string(const LidarAdOptions& options);

/// The observation representation and its world-model loss.
enum class RepresentationKind {
  kDlir,    ///< DLIR encoder + risk-weighted loss (no decoder)
  kBarlow,  ///< DreamerV3 MLP encoder + R2-Dreamer Barlow loss (detached embedding)
};

/// How the actor produces the executed action.
enum class ActionParametrisation {
  kResidual,  ///< residual actor: du ~ pi(. | feat, u_prev), a = tanh(u_prev + du)
  kAbsolute,  ///< absolute actor (DreamerV3 head); du := atanh(a_t) - atanh(a_{t-1}) for E_act
};

/// What the RSSM's GRU receives where DreamerV3 feeds the action.
enum class TransitionInputKind {
  kActionEmbedding,  ///< d_t = E_act([a_t; du_t])
  kAction,           ///< a_t only (no residual information)
};

std::string to_string(RepresentationKind k);
std::string to_string(ActionParametrisation k);
std::string to_string(TransitionInputKind k);

/// Which LIDAR-AD components a method switches on.
struct LidarAdComponents {
  RepresentationKind representation = RepresentationKind::kDlir;
  ActionParametrisation action = ActionParametrisation::kResidual;
  TransitionInputKind transition_input = TransitionInputKind::kActionEmbedding;
  bool arc = true;  ///< ARC-CL loss on (with the transition input above)
};

/// One selectable method.
struct LidarAdMethod {
  std::string name;         ///< e.g. "lidar-ad-no-arc"
  std::string description;  ///< one line for --help and logs
  LidarAdComponents components;
};

/// The five methods in table order: lidar-ad, lidar-ad-no-dlir, lidar-ad-no-resact,
/// lidar-ad-no-rawm-emb, lidar-ad-no-arc.
const std::vector<LidarAdMethod>& lidar_ad_methods();

/// True when `name` is one of lidar_ad_methods().
bool is_lidar_ad_method(const std::string& name);

/// The method called `name`; throws std::invalid_argument listing the valid names.
const LidarAdMethod& lidar_ad_method(const std::string& name);

}  // namespace lidarad::model
