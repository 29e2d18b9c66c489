#include "model/lidar_ad_options.h"

#include <stdexcept>

#include "core/options_yaml.h"

namespace lidarad::model {

void LidarAdOptions::validate() const {
  risk.validate();
  dlir.validate();
  rawm.validate();
  arc.validate();
}

LidarAdOptions lidar_ad_options_from_yaml(const YAML::Node& node) {
  return options_from_yaml<LidarAdOptions>(node, "lidar-ad options");
}

LidarAdOptions lidar_ad_options_from_yaml_string(const std::string& text) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(std::string("lidar-ad options: not valid YAML: ") + e.what());
  }
  return lidar_ad_options_from_yaml(node);
}

std::string lidar_ad_options_to_yaml_string(const LidarAdOptions& options) { return options_to_yaml_string(options); }

std::string to_string(RepresentationKind k) { return k == RepresentationKind::kDlir ? "dlir" : "barlow"; }
std::string to_string(ActionParametrisation k) {
  return k == ActionParametrisation::kResidual ? "residual" : "absolute";
}
std::string to_string(TransitionInputKind k) {
  return k == TransitionInputKind::kActionEmbedding ? "action_embedding" : "action";
}

const std::vector<LidarAdMethod>& lidar_ad_methods() {
  using R = RepresentationKind;
  using A = ActionParametrisation;
  using D = TransitionInputKind;
  static const std::vector<LidarAdMethod> methods = {
      {"lidar-ad", "LIDAR-AD: DLIR + residual actor + E_act([a; du]) transition input + ARC-CL",
       {R::kDlir, A::kResidual, D::kActionEmbedding, true}},
      {"lidar-ad-no-dlir", "LIDAR-AD with the R2-Dreamer MLP encoder and Barlow loss instead of DLIR",
       {R::kBarlow, A::kResidual, D::kActionEmbedding, true}},
      {"lidar-ad-no-resact", "LIDAR-AD with an absolute actor; du := atanh(a_t) - atanh(a_{t-1})",
       {R::kDlir, A::kAbsolute, D::kActionEmbedding, true}},
      {"lidar-ad-no-rawm-emb", "LIDAR-AD whose transition (and ARC-CL chains) take a_t only",
       {R::kDlir, A::kResidual, D::kAction, true}},
      {"lidar-ad-no-arc", "LIDAR-AD without the ARC-CL loss", {R::kDlir, A::kResidual, D::kActionEmbedding, false}},
  };
  return methods;
}

bool is_lidar_ad_method(const std::string& name) {
  for (const auto& m : lidar_ad_methods())
    if (m.name == name) return true;
  return false;
}

const LidarAdMethod& lidar_ad_method(const std::string& name) {
  for (const auto& m : lidar_ad_methods())
    if (m.name == name) return m;
  std::string list;
  for (const auto& m : lidar_ad_methods()) list += (list.empty() ? "" : ", ") + m.name;
  throw std::invalid_argument("unknown LIDAR-AD method '" + name + "'; expected one of: " + list);
}

}  // namespace lidarad::model
