// WorldModelOptions: size presets, validation and YAML (declared in model/wm_agent.h).
#include <cmath>
#include <map>
#include <stdexcept>

#include "core/options_yaml.h"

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
  need(replay_terminal_share >= 0 && replay_terminal_share < 1, "replay_terminal_share must be in [0, 1)");
  need(replay_terminal_share_actor || std::llround(replay_terminal_share * static_cast<double>(batch)) < batch,
       "replay_terminal_share_actor false needs round(replay_terminal_share * batch) < batch (the actor's sequences)");
  need(horizon >= 1, "horizon must be >= 1");
  need(gamma > 0 && gamma <= 1 && lambda >= 0 && lambda <= 1, "gamma must be in (0, 1] and lambda in [0, 1]");
  need(entropy >= 0, "entropy must be >= 0");
  need(actor_grad == "reinforce" || actor_grad == "dynamics",
       "actor_grad must be 'reinforce' or 'dynamics', got '" + actor_grad + "'");
  need(actor_min_std > 0 && actor_max_std > actor_min_std, "need 0 < actor_min_std < actor_max_std");
  need(explore_hold_steps >= 0 && explore_hold_length >= 1, "explore_hold_steps must be >= 0 and explore_hold_length >= 1");
  need(obs_norm_steps >= 0 && obs_norm_min_std > 0, "obs_norm_steps must be >= 0 and obs_norm_min_std > 0");
  need(retnorm_rate > 0 && retnorm_rate <= 1 && slow_rate > 0 && slow_rate <= 1 && slow_every >= 1,
       "retnorm_rate and slow_rate must be in (0, 1], slow_every >= 1");
  need(actor_average_rate >= 0 && actor_average_rate <= 1, "actor_average_rate must be in [0, 1] (0 = off)");
  need(evaluated_actor == "actor" || evaluated_actor == "averaged",
       "evaluated_actor must be 'actor' or 'averaged', got '" + evaluated_actor + "'");
  need(evaluated_actor != "averaged" || actor_average_rate > 0,
       "evaluated_actor 'averaged' needs an averaged actor (actor_average_rate > 0)");
  need(std::isfinite(action_change_penalty) && action_change_penalty >= 0,
       "action_change_penalty must be finite and >= 0 (0 = off)");
  need(free_nats >= 0 && barlow_lambda >= 0, "free_nats and barlow_lambda must be >= 0");
  need(terminal_weight >= 1, "terminal_weight must be >= 1 (1 = DreamerV3)");
  need(device == "cpu" || device == "cuda", "device must be 'cpu' or 'cuda', got '" + device + "'");
}

WorldModelOptions WorldModelOptions::from_yaml(const YAML::Node& given) {
  WorldModelOptions o;
  // run folders and checkpoints written before the process settings (model/process_settings.h)
  // hold these keys, always true: every process now does that, so true reads as a no-op, and
  // false asks for something an agent no longer decides
  const char* const legacy[] = {"flush_denormal", "tune_malloc"};
  bool has_legacy = false;
  if (given && given.IsMap()) {
    for (const char* key : legacy) has_legacy = has_legacy || given[key];
  }
  const YAML::Node node = has_legacy ? YAML::Clone(given) : given;
  for (const char* key : legacy) {
    if (!has_legacy || !node[key]) continue;
    bool on = false;
    try {
      on = node[key].as<bool>();
    } catch (const YAML::Exception&) {
    }
    if (!on) {
      throw std::invalid_argument(std::string("WorldModelOptions.") + key +
                                  ": is a process setting now (model/process_settings.h), applied by lidarad at start");
    }
    YAML::Node(node).remove(key);
  }
  if (node && node.IsMap() && node["size"]) {
    std::string name;
    try {
      name = node["size"].as<std::string>();
    } catch (const YAML::Exception&) {
      throw std::invalid_argument("WorldModelOptions.size: expected a preset name");
    }
    // a name that is no preset is only a label, as to_yaml() writes one for hand-set sizes, and
    // then every size it would have set must be given
    const bool all_sizes = node["deter"] && node["hidden"] && node["units"] && node["classes"];
    if (!all_sizes) o.apply_size_preset(name);
  }
  read_options(node, "WorldModelOptions", &o);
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

std::string WorldModelOptions::to_yaml() const { return options_to_yaml_string(*this); }

}  // namespace lidarad::model::wm
