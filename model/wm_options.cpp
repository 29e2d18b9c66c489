// WorldModelOptions: size presets, validation and YAML (declared in model/wm_agent.h).
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "core/yaml_number.h"

#include "model/wm_agent.h"

namespace lidarad::model::wm {

void WorldModelOptions::apply_size_preset(const std::string& name) {
  struct Preset {
    int64_t deter, hidden, units, classes;
  };
  // stoch = 32 everywhere (spec §1.2); "cpu" is this project's 2-core default (docs/world-model.md)
  static const std::map<std::string, Preset> presets = {
      {"cpu", {256, 128, 128, 8}},
      {"size1m", {512, 64, 64, 4}},
      {"size12m", {2048, 256, 256, 16}},
      {"deter512", {512, 256, 256, 16}},
  };
  const auto it = presets.find(name);
  if (it == presets.end()) {
    throw std::invalid_argument("WorldModelOptions: unknown size preset '" + name +
                                "' (expected cpu, size1m, size12m or deter512)");
  }
  size = name;
  deter = it->second.deter;
  hidden = it->second.hidden;
  units = it->second.units;
  classes = it->second.classes;
  stoch = 32;
  blocks = 8;
}

void WorldModelOptions::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("WorldModelOptions: " + what);
  };
  need(method == "dreamerv3" || method == "r2dreamer", "method must be 'dreamerv3' or 'r2dreamer', got '" + method + "'");
  need(deter > 0 && hidden > 0 && units > 0 && stoch > 0 && classes > 1 && blocks > 0, "sizes must be > 0 (classes > 1)");
  need(deter % blocks == 0, "deter must be divisible by blocks");
  need(encoder_layers >= 1 && decoder_layers >= 0 && reward_layers >= 0 && continue_layers >= 0 && actor_layers >= 0 &&
           critic_layers >= 0,
       "layer counts must be >= 0 (encoder_layers >= 1)");
  need(unimix >= 0 && unimix < 1, "unimix must be in [0, 1)");
  need(train_ratio > 0, "train_ratio must be > 0");
  need(batch >= 1 && length >= 2, "batch must be >= 1 and length >= 2");
  need(batch * length >= 2, "batch * length must be >= 2 (Barlow statistics)");
  need(replay_capacity >= batch * length, "replay_capacity must hold at least batch * length steps");
  need(replay_context == 0 || replay_context == 1, "replay_context must be 0 or 1");
  need(horizon >= 1, "horizon must be >= 1");
  need(gamma > 0 && gamma <= 1 && lambda >= 0 && lambda <= 1, "gamma must be in (0, 1] and lambda in [0, 1]");
  need(entropy >= 0, "entropy must be >= 0");
  need(actor_grad == "reinforce" || actor_grad == "dynamics",
       "actor_grad must be 'reinforce' or 'dynamics', got '" + actor_grad + "'");
  need(actor_min_std > 0 && actor_max_std > actor_min_std, "need 0 < actor_min_std < actor_max_std");
  need(retnorm_rate > 0 && retnorm_rate <= 1 && slow_rate > 0 && slow_rate <= 1 && slow_every >= 1,
       "retnorm_rate and slow_rate must be in (0, 1], slow_every >= 1");
  need(free_nats >= 0 && barlow_lambda >= 0, "free_nats and barlow_lambda must be >= 0");
  need(device == "cpu" || device == "cuda", "device must be 'cpu' or 'cuda', got '" + device + "'");
}

namespace {

// one entry per key: how to read it from YAML and how to write it
struct Field {
  std::function<void(WorldModelOptions&, const YAML::Node&)> read;
  std::function<void(const WorldModelOptions&, YAML::Emitter&)> write;
};

// doubles as their shortest round-trip text, everything else as yaml-cpp writes it
template <typename T>
void emit(YAML::Emitter& e, const T& v) {
  if constexpr (std::is_same_v<T, double>)
    e << shortest_double(v);
  else
    e << v;
}

template <typename T>
Field field(T WorldModelOptions::*member) {
  return {[member](WorldModelOptions& o, const YAML::Node& n) { o.*member = n.as<T>(); },
          [member](const WorldModelOptions& o, YAML::Emitter& e) { emit(e, o.*member); }};
}

template <typename T>
Field opt_field(T OptimizerOptions::*member) {
  return {[member](WorldModelOptions& o, const YAML::Node& n) { o.optimizer.*member = n.as<T>(); },
          [member](const WorldModelOptions& o, YAML::Emitter& e) { emit(e, o.optimizer.*member); }};
}

const std::vector<std::pair<std::string, Field>>& fields() {
  using O = WorldModelOptions;
  static const std::vector<std::pair<std::string, Field>> f = {
      {"method", field(&O::method)},
      {"size", field(&O::size)},
      {"deter", field(&O::deter)},
      {"hidden", field(&O::hidden)},
      {"units", field(&O::units)},
      {"stoch", field(&O::stoch)},
      {"classes", field(&O::classes)},
      {"blocks", field(&O::blocks)},
      {"encoder_layers", field(&O::encoder_layers)},
      {"decoder_layers", field(&O::decoder_layers)},
      {"reward_layers", field(&O::reward_layers)},
      {"continue_layers", field(&O::continue_layers)},
      {"actor_layers", field(&O::actor_layers)},
      {"critic_layers", field(&O::critic_layers)},
      {"unimix", field(&O::unimix)},
      {"train_ratio", field(&O::train_ratio)},
      {"batch", field(&O::batch)},
      {"length", field(&O::length)},
      {"replay_capacity", field(&O::replay_capacity)},
      {"replay_context", field(&O::replay_context)},
      {"replay_online", field(&O::replay_online)},
      {"horizon", field(&O::horizon)},
      {"gamma", field(&O::gamma)},
      {"lambda", field(&O::lambda)},
      {"entropy", field(&O::entropy)},
      {"actor_min_std", field(&O::actor_min_std)},
      {"actor_max_std", field(&O::actor_max_std)},
      {"actor_grad", field(&O::actor_grad)},
      {"critic_context", field(&O::critic_context)},
      {"retnorm_rate", field(&O::retnorm_rate)},
      {"slow_rate", field(&O::slow_rate)},
      {"slow_every", field(&O::slow_every)},
      {"slowreg", field(&O::slowreg)},
      {"free_nats", field(&O::free_nats)},
      {"barlow_lambda", field(&O::barlow_lambda)},
      {"scale_rec", field(&O::scale_rec)},
      {"scale_rew", field(&O::scale_rew)},
      {"scale_con", field(&O::scale_con)},
      {"scale_dyn", field(&O::scale_dyn)},
      {"scale_rep", field(&O::scale_rep)},
      {"scale_barlow", field(&O::scale_barlow)},
      {"scale_policy", field(&O::scale_policy)},
      {"scale_value", field(&O::scale_value)},
      {"scale_repval", field(&O::scale_repval)},
      {"seed", field(&O::seed)},
      {"device", field(&O::device)},
      {"flush_denormal", field(&O::flush_denormal)},
      {"tune_malloc", field(&O::tune_malloc)},
  };
  return f;
}

const std::vector<std::pair<std::string, Field>>& optimizer_fields() {
  using P = OptimizerOptions;
  static const std::vector<std::pair<std::string, Field>> f = {
      {"kind", opt_field(&P::kind)},   {"lr", opt_field(&P::lr)},
      {"eps", opt_field(&P::eps)},     {"beta1", opt_field(&P::beta1)},
      {"beta2", opt_field(&P::beta2)}, {"agc", opt_field(&P::agc)},
      {"agc_pmin", opt_field(&P::agc_pmin)}, {"warmup", opt_field(&P::warmup)},
      {"actor_lr_scale", opt_field(&P::actor_lr_scale)}, {"critic_lr_scale", opt_field(&P::critic_lr_scale)},
  };
  return f;
}

const Field* find_field(const std::vector<std::pair<std::string, Field>>& list, const std::string& key) {
  for (const auto& [name, f] : list)
    if (name == key) return &f;
  return nullptr;
}

}  // namespace

WorldModelOptions WorldModelOptions::from_yaml(const YAML::Node& node) {
  WorldModelOptions o;
  if (!node || node.IsNull()) return o;
  if (!node.IsMap()) throw std::invalid_argument("WorldModelOptions: expected a YAML mapping");
  if (node["size"]) o.apply_size_preset(node["size"].as<std::string>());
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (key == "size") continue;
    try {
      if (key == "optimizer") {
        if (!kv.second.IsMap()) throw std::invalid_argument("WorldModelOptions: 'optimizer' must be a mapping");
        for (const auto& okv : kv.second) {
          const auto okey = okv.first.as<std::string>();
          const Field* f = find_field(optimizer_fields(), okey);
          if (!f) throw std::invalid_argument("WorldModelOptions: unknown key 'optimizer." + okey + "'");
          f->read(o, okv.second);
        }
        continue;
      }
      const Field* f = find_field(fields(), key);
      if (!f) throw std::invalid_argument("WorldModelOptions: unknown key '" + key + "'");
      f->read(o, kv.second);
    } catch (const YAML::Exception& e) {
      throw std::invalid_argument("WorldModelOptions: bad value for '" + key + "': " + e.what());
    }
  }
  o.validate();
  return o;
}

WorldModelOptions WorldModelOptions::from_yaml_string(const std::string& text) {
  try {
    return from_yaml(YAML::Load(text));
  } catch (const YAML::ParserException& e) {
    throw std::invalid_argument(std::string("WorldModelOptions: YAML parse error: ") + e.what());
  }
}

std::string WorldModelOptions::to_yaml() const {
  YAML::Emitter e;
  e << YAML::BeginMap;
  for (const auto& [name, f] : fields()) {
    e << YAML::Key << name << YAML::Value;
    f.write(*this, e);
  }
  e << YAML::Key << "optimizer" << YAML::Value << YAML::BeginMap;
  for (const auto& [name, f] : optimizer_fields()) {
    e << YAML::Key << name << YAML::Value;
    f.write(*this, e);
  }
  e << YAML::EndMap << YAML::EndMap;
  return e.c_str();
}

}  // namespace lidarad::model::wm
