// Tests apps/train.cpp: a short SAC run writes its run directory and checkpoints, --resume
// continues from the latest checkpoint, bad input writes nothing.
#include "apps/train.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cosim/error.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

TEST(Train, RunsCheckpointsAndResumes) {
  const std::string dir = testing::temp_dir("train");
  const std::string cfg = dir + "/sac.yaml";
  std::ofstream(cfg) << "hidden_sizes: [32, 32]\nbatch_size: 32\nwarmup_steps: 100\nreplay_capacity: 5000\n";
  TrainOptions o;
  o.agent = "sac";
  o.scenario = testing::scenario_path("straight_net");
  o.density = 0.1;
  o.steps = 300;
  o.seed = 3;
  o.out = dir + "/run";
  o.agent_config = cfg;
  o.eval_every = 200;
  o.eval_episodes = 1;
  o.checkpoint_every = 150;
  o.log_every = 100;
  o.progress = false;
  const auto a = run_train(o);
  EXPECT_EQ(a.env_steps, 300);
  EXPECT_FALSE(a.interrupted);
  EXPECT_GE(a.updates, 190);  // one gradient step per env step after the 100 warm-up steps
  EXPECT_TRUE(std::filesystem::exists(o.out + "/config.yaml"));
  EXPECT_TRUE(std::filesystem::exists(o.out + "/checkpoints/latest"));
  std::ifstream latest(o.out + "/checkpoints/latest");
  std::string name;
  latest >> name;
  EXPECT_EQ(name, "step_300");
  // metrics.jsonl has train and eval records
  int train_records = 0, eval_records = 0;
  std::ifstream m(o.out + "/metrics.jsonl");
  for (std::string line; std::getline(m, line);) {
    const auto j = nlohmann::json::parse(line);
    train_records += j["type"] == "train";
    eval_records += j["type"] == "eval";
  }
  EXPECT_EQ(train_records, 3);
  EXPECT_GE(eval_records, 1);  // evaluations run between episodes, and always at the end
  // a new run into the same directory is refused; --resume continues to a higher step count
  EXPECT_THROW(run_train(o), InputError);
  TrainOptions r;
  r.resume = o.out;
  r.steps = 450;
  r.steps_given = true;
  r.progress = false;
  const auto b = run_train(r);
  EXPECT_EQ(b.env_steps, 450);
  EXPECT_GE(b.updates, a.updates + 140);
}

TEST(Train, UnknownAgentAndBadOptionsWriteNothing) {
  const std::string dir = testing::temp_dir("train-bad");
  TrainOptions o;
  o.agent = "alphago";
  o.scenario = testing::scenario_path("straight_net");
  o.out = dir + "/a";
  o.progress = false;
  EXPECT_THROW(run_train(o), InputError);
  o.agent = "sac";
  o.agent_config = dir + "/bad.yaml";
  std::ofstream(o.agent_config) << "learning_rate_typo: 1\n";
  EXPECT_THROW(run_train(o), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/a"));
}

}  // namespace
}  // namespace lidarad::apps
