#include "model/lidar_ad_options.h"

#include "core/yaml_number.h"

#include <set>
#include <sstream>
#include <stdexcept>

namespace lidarad::model {
namespace {

// reads the fields a struct visits from one YAML map and remembers which keys it knew
class YamlReader {
 public:
  YamlReader(const YAML::Node& node, std::string where) : node_(node), where_(std::move(where)) {}

  void operator()(const char* key, double& field) { read(key, field); }
  void operator()(const char* key, int& field) { read(key, field); }
  void operator()(const char* key, bool& field) { read(key, field); }
  void operator()(const char* key, CurvatureSource& field) {
    std::string s;
    if (read(key, s)) field = curvature_source_from_string(s);
  }
  void operator()(const char* key, RiskBlockNormalisation& field) {
    std::string s;
    if (read(key, s)) field = risk_block_normalisation_from_string(s);
  }

  // throws for every key of the map that no field claimed
  void reject_unknown() const {
    for (const auto& kv : node_) {
      const auto key = kv.first.as<std::string>();
      if (!known_.count(key)) {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        throw std::invalid_argument("lidar-ad options: unknown key '" + key + "' in '" + where_ +
                                    "'; known keys: " + list);
      }
    }
  }

 private:
  template <class T>
  bool read(const char* key, T& field) {
    known_.insert(key);
    const auto value = node_[key];
    if (!value) return false;
    try {
      field = value.as<T>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument("lidar-ad options: '" + where_ + "." + key + "' has a value of the wrong type");
    }
    return true;
  }

  YAML::Node node_;
  std::string where_;
  std::set<std::string> known_;
};

// writes the fields a struct visits into a YAML emitter map
class YamlWriter {
 public:
  explicit YamlWriter(YAML::Emitter& out) : out_(out) {}
  void operator()(const char* key, double field) { out_ << YAML::Key << key << YAML::Value << shortest_double(field); }
  void operator()(const char* key, int field) { out_ << YAML::Key << key << YAML::Value << field; }
  void operator()(const char* key, bool field) { out_ << YAML::Key << key << YAML::Value << field; }
  void operator()(const char* key, CurvatureSource field) {
    out_ << YAML::Key << key << YAML::Value << to_string(field);
  }
  void operator()(const char* key, RiskBlockNormalisation field) {
    out_ << YAML::Key << key << YAML::Value << to_string(field);
  }

 private:
  YAML::Emitter& out_;
};

template <class Options>
void read_section(const YAML::Node& root, const char* name, Options* options) {
  const auto node = root[name];
  if (!node) return;
  if (!node.IsMap()) throw std::invalid_argument(std::string("lidar-ad options: '") + name + "' must be a map");
  YamlReader reader(node, name);
  options->visit(reader);
  reader.reject_unknown();
}

template <class Options>
void write_section(YAML::Emitter& out, const char* name, Options options) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  YamlWriter writer(out);
  options.visit(writer);
  out << YAML::EndMap;
}

}  // namespace

void LidarAdOptions::validate() const {
  risk.validate();
  dlir.validate();
  rawm.validate();
  arc.validate();
}

LidarAdOptions lidar_ad_options_from_yaml(const YAML::Node& node) {
  LidarAdOptions options;
  if (!node || node.IsNull()) return options;
  if (!node.IsMap()) throw std::invalid_argument("lidar-ad options: expected a YAML map with risk/dlir/rawm/arc");
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (key != "risk" && key != "dlir" && key != "rawm" && key != "arc") {
      throw std::invalid_argument("lidar-ad options: unknown section '" + key +
                                  "'; known sections: risk, dlir, rawm, arc");
    }
  }
  read_section(node, "risk", &options.risk);
  read_section(node, "dlir", &options.dlir);
  read_section(node, "rawm", &options.rawm);
  read_section(node, "arc", &options.arc);
  options.validate();
  return options;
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

std::string lidar_ad_options_to_yaml_string(const LidarAdOptions& options) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  write_section(out, "risk", options.risk);
  write_section(out, "dlir", options.dlir);
  write_section(out, "rawm", options.rawm);
  write_section(out, "arc", options.arc);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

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
