// Tests model/wm_options.cpp: presets, validation, YAML round trip and unknown keys.
#include <gtest/gtest.h>

#include "model/wm_agent.h"

namespace lidarad::model::wm {
namespace {

TEST(WmOptions, PresetsSetSizes) {
  WorldModelOptions o;
  EXPECT_EQ(o.size, "cpu");
  EXPECT_EQ(o.deter, 256);
  o.apply_size_preset("deter512");
  EXPECT_EQ(o.deter, 512);
  EXPECT_EQ(o.hidden, 256);
  EXPECT_EQ(o.units, 256);
  EXPECT_EQ(o.classes, 16);
  o.apply_size_preset("size12m");
  EXPECT_EQ(o.deter, 2048);
  o.apply_size_preset("size1m");
  EXPECT_EQ(o.hidden, 64);
  EXPECT_EQ(o.classes, 4);
  EXPECT_THROW(o.apply_size_preset("size7m"), std::invalid_argument);
}

TEST(WmOptions, YamlRoundTrip) {
  auto o = WorldModelOptions::from_yaml_string(
      "method: r2dreamer\nsize: deter512\nunits: 64\ntrain_ratio: 64\nseed: 12\n"
      "optimizer: {kind: adam, lr: 0.001, warmup: 10, actor_lr_scale: 0.3}\n");
  EXPECT_EQ(o.method, "r2dreamer");
  EXPECT_EQ(o.deter, 512);   // from the preset
  EXPECT_EQ(o.units, 64);    // explicit key overrides the preset
  EXPECT_EQ(o.seed, 12u);
  EXPECT_EQ(o.optimizer.kind, "adam");
  EXPECT_DOUBLE_EQ(o.optimizer.lr, 1e-3);
  EXPECT_DOUBLE_EQ(o.optimizer.actor_lr_scale, 0.3);
  EXPECT_DOUBLE_EQ(o.optimizer.critic_lr_scale, 1.0);  // default
  const auto back = WorldModelOptions::from_yaml_string(o.to_yaml());
  EXPECT_EQ(back.to_yaml(), o.to_yaml());
  EXPECT_EQ(back.units, 64);
  EXPECT_DOUBLE_EQ(back.gamma, 1.0 - 1.0 / 333.0);
}

TEST(WmOptions, RejectsUnknownKeysAndBadValues) {
  EXPECT_THROW(WorldModelOptions::from_yaml_string("detr: 512\n"), std::invalid_argument);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("optimizer: {lrr: 1}\n"), std::invalid_argument);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("method: planet\n"), std::invalid_argument);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("deter: abc\n"), std::invalid_argument);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("deter: 20\n"), std::invalid_argument);  // not / 8 blocks
  EXPECT_THROW(WorldModelOptions::from_yaml_string("device: tpu\n"), std::invalid_argument);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("replay_terminal_share: 1\n"), std::invalid_argument);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("replay_terminal_share: -0.1\n"), std::invalid_argument);
  EXPECT_DOUBLE_EQ(WorldModelOptions::from_yaml_string("replay_terminal_share: 0.25\n").replay_terminal_share, 0.25);
  EXPECT_NO_THROW(WorldModelOptions::from_yaml_string(""));
  // the per-agent switches of older run folders are process settings now (model/process_settings.h)
  EXPECT_EQ(WorldModelOptions::from_yaml_string("flush_denormal: true\ntune_malloc: true\ndeter: 64\n").deter, 64);
  EXPECT_THROW(WorldModelOptions::from_yaml_string("tune_malloc: false\n"), std::invalid_argument);
  // hand-set sizes under a label that is no preset read back as written; a bare unknown name is refused
  WorldModelOptions custom;
  custom.size = "tiny";
  custom.deter = 32;
  EXPECT_EQ(WorldModelOptions::from_yaml_string(custom.to_yaml()).to_yaml(), custom.to_yaml());
  EXPECT_THROW(WorldModelOptions::from_yaml_string("size: tiny\n"), std::invalid_argument);
  EXPECT_EQ(WorldModelOptions{}.to_yaml().find("flush_denormal"), std::string::npos);
}

}  // namespace
}  // namespace lidarad::model::wm
