// Tests apps/train.cpp: a short SAC run writes its run directory and checkpoints, --resume
// continues from the latest checkpoint, bad input writes nothing, and a short DreamerV3 run learns
// to drive on a straight road (its evaluation beats a random policy and the untrained agent).
#include "apps/train.h"
#include "model/process_settings.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <thread>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <utility>
#include <vector>
#include <iostream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "apps/agent_factory.h"
#include "apps/agent_policy.h"
#include "apps/eval.h"
#include "apps/run_dir.h"
#include "apps/scenario_loader.h"
#include "core/error.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

// a small SAC run on straight_net in a fresh folder `name` (run directory <dir>/run), no progress lines
TrainOptions small_sac_run(const std::string& name, uint64_t seed) {
  const std::string dir = testing::temp_dir(name);
  const std::string cfg = dir + "/sac.yaml";
  std::ofstream(cfg) << "hidden_sizes: [32, 32]\nbatch_size: 32\nwarmup_steps: 100\nreplay_capacity: 5000\n";
  TrainOptions o;
  o.agent = "sac";
  o.scenario = testing::scenario_path("straight_net");
  o.seed = seed;
  o.out = dir + "/run";
  o.agent_config = cfg;
  o.eval_episodes = 1;
  o.progress = false;
  return o;
}

// scenarios/straight.yaml with no traffic and episodes cut to `horizon` steps, written as <dir>/<name>.yaml
std::string short_straight_scenario(const std::string& dir, const std::string& name, int horizon) {
  YAML::Node scenario = YAML::LoadFile(testing::scenario_path("straight"));
  scenario["name"] = name;
  scenario["traffic"]["density"] = 0.0;
  scenario["task"]["horizon"] = horizon;
  const std::string file = dir + "/" + name + ".yaml";
  std::ofstream f(file);
  f << scenario << "\n";
  return file;
}

TEST(Train, RunsCheckpointsAndResumes) {
  TrainOptions o = small_sac_run("train", 3);
  o.density = 0.1;
  o.steps = 300;
  o.eval_every = 200;
  o.checkpoint_every = 150;
  o.log_every = 100;
  const auto a = run_train(o);
  EXPECT_EQ(a.env_steps, 300);
  EXPECT_FALSE(a.interrupted);
  EXPECT_GE(a.updates, 190);  // one gradient step per env step after the 100 warm-up steps
  ASSERT_TRUE(std::filesystem::exists(o.out + "/config.yaml"));
  // both densities print as given (0.1), not as the 17-digit double 0.10000000000000001
  const YAML::Node config = YAML::LoadFile(o.out + "/config.yaml");
  EXPECT_EQ(config["train"]["density"].Scalar(), "0.1");
  EXPECT_EQ(config["scenario"]["density"].Scalar(), "0.1");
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

// A checkpoint stores the step of the next periodic one, past its own: a run resumed from it (after
// a crash, when no final checkpoint was written) does not write another at its first episode end.
TEST(Train, CheckpointsStoreTheStepOfTheNextOne) {
  TrainOptions o = small_sac_run("train-next-ck", 3);
  // episodes of at most 40 steps, so several periodic checkpoints (written between episodes)
  o.scenario = short_straight_scenario(std::filesystem::path(o.out).parent_path().string(), "short", 40);
  o.density = 0.0;
  o.steps = 250;
  o.eval_every = 0;
  o.checkpoint_every = 60;
  o.log_every = 100;
  run_train(o);
  int checkpoints = 0;
  for (const auto& entry : std::filesystem::directory_iterator(o.out + "/checkpoints")) {
    if (!entry.is_directory()) continue;
    std::ifstream t(entry.path() / "trainer.json");
    const auto j = nlohmann::json::parse(t);
    EXPECT_GT(j.at("next_checkpoint").get<long long>(), j.at("env_steps").get<long long>()) << entry.path();
    ++checkpoints;
  }
  EXPECT_EQ(checkpoints, 2);  // the newest periodic one and the final one (older ones are pruned)
}

// --keep-eval-checkpoints: one eval_N folder per evaluation (eval records of metrics.jsonl), each
// an agent that loads and scores the same deterministic return as the evaluation that logged it;
// the option is stored with the run, so a resumed run keeps them too
TEST(Train, KeepEvalCheckpointsStoresTheAgentOfEveryEvaluation) {
  TrainOptions o = small_sac_run("train-eval-ck", 5);
  o.density = 0.0;
  o.steps = 150;
  o.eval_every = 0;  // only at the end: the first episode outlasts the run
  o.checkpoint_every = 50;
  o.log_every = 50;
  o.keep_eval_checkpoints = true;
  run_train(o);
  TrainOptions r;
  r.resume = o.out;
  r.steps = 300;
  r.steps_given = true;
  r.progress = false;
  run_train(r);
  std::vector<std::pair<long long, double>> evals;
  std::ifstream m(o.out + "/metrics.jsonl");
  for (std::string line; std::getline(m, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "eval") evals.emplace_back(j["env_step"].get<long long>(), j["eval/return"].get<double>());
  }
  ASSERT_EQ(evals.size(), 2u);
  const RunDir run(o.out);
  for (const auto& [step, ret] : evals) {
    ASSERT_TRUE(std::filesystem::exists(run.eval_checkpoint(step))) << step;
    EvalOptions e;
    e.scenario = o.scenario;
    e.density = 0.0;
    e.checkpoint = run.eval_checkpoint(step);
    e.episodes = 1;
    e.progress = false;
    EXPECT_NEAR(run_eval(e).summary.reward.mean, ret, 1e-6) << step;
  }
  // the step_N checkpoints are still pruned to the two newest
  int steps_kept = 0;
  for (const auto& entry : std::filesystem::directory_iterator(run.checkpoints()))
    steps_kept += entry.path().filename().string().rfind("step_", 0) == 0;
  EXPECT_EQ(steps_kept, 2);
}

// The agent options of tiny_dreamer_run's tests: a DreamerV3 small enough to train in seconds (YAML,
// one key per line, so that a test can append its own keys).
const std::string kTinyDreamerYaml =
    "deter: 32\nhidden: 32\nunits: 32\nbatch: 4\nlength: 16\ntrain_ratio: 64\noptimizer: {lr: 3.0e-4, warmup: 10}\n";

// A 400-step DreamerV3 run with agent options `cfg` on `scenario` (seed 7, an evaluation of one
// episode every 200 steps, a record every 100; `tweak` changes the options) into `out`: its
// metrics.jsonl records without the timings, which are the machine's.
std::vector<nlohmann::json> tiny_dreamer_run(const std::string& out, const std::string& scenario, const std::string& cfg,
                                             const std::function<void(TrainOptions&)>& tweak) {
  TrainOptions o;
  o.agent = "dreamerv3";
  o.scenario = scenario;
  o.density = 0.0;
  o.seed = 7;
  o.steps = 400;
  o.eval_every = 200;
  o.eval_episodes = 1;
  o.log_every = 100;
  o.agent_config = cfg;
  o.out = out;
  o.progress = false;
  tweak(o);
  const auto r = run_train(o);
  EXPECT_EQ(r.env_steps, 400);
  std::vector<nlohmann::json> records;
  std::ifstream m(o.out + "/metrics.jsonl");
  for (std::string line; std::getline(m, line);) {
    auto j = nlohmann::json::parse(line);
    for (const char* timing : {"env_steps_per_second", "updates_per_second"}) j.erase(timing);
    records.push_back(std::move(j));
  }
  return records;
}

// writing a checkpoint only reads the agent: a world-model run that checkpoints every 100 steps logs
// the same losses, returns and evaluations as the same run with no checkpoint until its end (the
// update rates, timings of the machine, are left out of the comparison). Checkpoints and
// evaluations fall due at episode ends, so the episodes are cut to 50 steps.
TEST(Train, WritingCheckpointsDoesNotChangeTheRun) {
  const std::string dir = testing::temp_dir("train-ck-inert");
  const std::string scenario_file = short_straight_scenario(dir, "straight-50", 50);
  const std::string cfg = dir + "/dreamerv3.yaml";
  std::ofstream(cfg) << kTinyDreamerYaml;
  auto run = [&](const std::string& name, int64_t checkpoint_every) {
    return tiny_dreamer_run(dir + "/" + name, scenario_file, cfg, [&](TrainOptions& o) { o.checkpoint_every = checkpoint_every; });
  };
  const auto often = run("often", 100);
  const auto once = run("once", 100000);
  int evals = 0;
  for (const auto& j : often) evals += j["type"] == "eval";
  EXPECT_EQ(evals, 2);
  ASSERT_GE(often.size(), 6u);  // and a train record every 100 steps, three of them after a checkpoint
  ASSERT_EQ(often.size(), once.size());
  for (size_t i = 0; i < often.size(); ++i) EXPECT_EQ(often[i], once[i]) << "record " << i;
  // the frequent run wrote a checkpoint every 100 steps, pruned to the two newest
  int steps_kept = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir + "/often/checkpoints"))
    steps_kept += entry.path().filename().string().rfind("step_", 0) == 0;
  EXPECT_EQ(steps_kept, 2);
}

// SIGINT / SIGTERM end the run at the next env step with a checkpoint, and skip the evaluation
// that would otherwise run first (minutes of episodes for a slow policy). The signal is sent once
// the run has written its first train record, so the test waits on the run, not on a clock.
TEST(Train, StopSignalWritesACheckpointWithoutEvaluatingFirst) {
  TrainOptions o = small_sac_run("train-stop", 4);
  o.density = 0.0;
  o.steps = 100000;
  o.eval_every = 1;  // an evaluation is due at every episode end
  o.checkpoint_every = 100000;
  o.log_every = 50;
  std::thread stopper([&] {
    for (;;) {
      std::ifstream m(o.out + "/metrics.jsonl");
      std::string line;
      if (std::getline(m, line) && line.find("\"train\"") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    kill(getpid(), SIGINT);
  });
  const auto r = run_train(o);
  stopper.join();
  EXPECT_TRUE(r.interrupted);
  EXPECT_LT(r.env_steps, o.steps);
  std::ifstream latest(o.out + "/checkpoints/latest");
  std::string name;
  latest >> name;
  EXPECT_EQ(name, "step_" + std::to_string(r.env_steps));
  std::ifstream m(o.out + "/metrics.jsonl");
  for (std::string line; std::getline(m, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "eval") {
      EXPECT_LT(j["env_step"].get<long long>(), r.env_steps) << "evaluated after the signal";
    }
  }
}

// the averaged actor (actor_average_rate) is a diagnostic: the same run with it and --eval-averaged
// logs the same training records and evaluations as without it, plus one eval_averaged record per
// evaluation; eval --averaged-actor loads it from the checkpoint and refuses a run without one.
TEST(Train, AveragedActorEvaluationIsLoggedAndLeavesTheRunUnchanged) {
  const std::string dir = testing::temp_dir("train-averaged");
  const std::string scenario_file = short_straight_scenario(dir, "straight-50", 50);
  const std::string base = kTinyDreamerYaml;
  std::ofstream(dir + "/plain.yaml") << base;
  std::ofstream(dir + "/averaged.yaml") << base << "actor_average_rate: 0.1\n";
  auto run = [&](const std::string& name, bool averaged) {
    std::vector<nlohmann::json> records, averaged_records;
    for (auto& j : tiny_dreamer_run(dir + "/" + name, scenario_file, dir + "/" + name + ".yaml",
                                    [&](TrainOptions& o) { o.eval_averaged = averaged; }))
      (j["type"] == "eval_averaged" ? averaged_records : records).push_back(std::move(j));
    return std::make_pair(records, averaged_records);
  };
  const auto plain = run("plain", false);
  const auto averaged = run("averaged", true);
  EXPECT_TRUE(plain.second.empty());
  ASSERT_EQ(plain.first.size(), averaged.first.size());
  for (size_t i = 0; i < plain.first.size(); ++i) EXPECT_EQ(plain.first[i], averaged.first[i]) << "record " << i;
  ASSERT_EQ(averaged.second.size(), 2u);  // at 200 steps and at the end
  for (const auto& j : averaged.second) EXPECT_TRUE(j.contains("eval_averaged/success_rate"));

  EvalOptions e;
  e.scenario = scenario_file;
  e.episodes = 1;
  e.averaged_actor = true;
  e.progress = false;
  EXPECT_THROW(run_eval(e), InputError);  // needs a checkpoint
  e.checkpoint = dir + "/averaged";
  const auto r = run_eval(e);
  EXPECT_EQ(r.summary.reward.mean, averaged.second.back()["eval_averaged/return"].get<double>());
  e.checkpoint = dir + "/plain";
  EXPECT_THROW(run_eval(e), InputError);  // trained without an averaged actor

  // an agent without one is refused before anything is written
  TrainOptions o;
  o.agent = "sac";
  o.scenario = scenario_file;
  o.eval_averaged = true;
  o.out = dir + "/sac";
  o.progress = false;
  EXPECT_THROW(run_train(o), InputError);
  EXPECT_FALSE(std::filesystem::exists(o.out + "/config.yaml"));
}

// evaluated_actor: averaged makes the averaged actor the protocol's policy: the run trains as one
// that only scores it (--eval-averaged), its eval/* records are that run's eval_averaged/* ones and
// --eval-actor's eval_actor/* records are its eval/* ones; `lidarad eval --checkpoint` acts with
// the averaged actor unless --actor is given. The flags that would score an actor twice are refused.
TEST(Train, EvaluatedAveragedActorIsTheProtocolsPolicy) {
  const std::string dir = testing::temp_dir("train-evaluated-averaged");
  const std::string scenario_file = short_straight_scenario(dir, "straight-50", 50);
  const std::string base = kTinyDreamerYaml + "actor_average_rate: 0.1\n";
  std::ofstream(dir + "/scored.yaml") << base;
  std::ofstream(dir + "/evaluated.yaml") << base << "evaluated_actor: averaged\n";
  const auto scored = tiny_dreamer_run(dir + "/scored", scenario_file, dir + "/scored.yaml",
                                       [](TrainOptions& o) { o.eval_averaged = true; });
  const auto evaluated = tiny_dreamer_run(dir + "/evaluated", scenario_file, dir + "/evaluated.yaml",
                                          [](TrainOptions& o) { o.eval_actor = true; });
  // the same records, with the two evaluations' names swapped
  auto renamed = [](nlohmann::json j, const std::string& from, const std::string& to) {
    if (j["type"] != from) return j;
    nlohmann::json r{{"type", to}};
    for (auto& [k, v] : j.items())
      if (k != "type") r[k.rfind(from + "/", 0) == 0 ? to + k.substr(from.size()) : k] = v;
    return r;
  };
  // in the order of (env step, type): each run logs its protocol evaluation before the diagnostic one
  auto ordered = [](std::vector<nlohmann::json> records) {
    std::stable_sort(records.begin(), records.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
      return std::make_pair(a["env_step"].get<long long>(), a["type"].get<std::string>()) <
             std::make_pair(b["env_step"].get<long long>(), b["type"].get<std::string>());
    });
    return records;
  };
  std::vector<nlohmann::json> expected;
  for (const auto& j : scored) expected.push_back(renamed(renamed(j, "eval", "eval_actor"), "eval_averaged", "eval"));
  expected = ordered(expected);
  const auto got = ordered(evaluated);
  ASSERT_EQ(got.size(), expected.size());
  int evaluations = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i], expected[i]) << "record " << i;
    evaluations += got[i]["type"] == "eval";
  }
  EXPECT_EQ(evaluations, 2);
  nlohmann::json last_actor, last_averaged;
  for (const auto& j : evaluated) {
    if (j["type"] == "eval") last_averaged = j;
    if (j["type"] == "eval_actor") last_actor = j;
  }
  // the two actors drive differently, so the comparison above tells them apart
  ASSERT_NE(last_averaged["eval/return"].get<double>(), last_actor["eval_actor/return"].get<double>());

  EvalOptions e;
  e.scenario = scenario_file;
  e.episodes = 1;
  e.progress = false;
  e.checkpoint = dir + "/evaluated";
  EXPECT_EQ(run_eval(e).summary.reward.mean, last_averaged["eval/return"].get<double>());
  e.actor = true;
  EXPECT_EQ(run_eval(e).summary.reward.mean, last_actor["eval_actor/return"].get<double>());
  e.averaged_actor = true;
  EXPECT_THROW(run_eval(e), InputError);  // two actors asked for
  e.checkpoint = dir + "/scored";  // the actor is its evaluated policy: eval acts with it by default
  e.actor = false;
  e.averaged_actor = false;
  EXPECT_EQ(run_eval(e).summary.reward.mean, last_actor["eval_actor/return"].get<double>());

  auto refused = [&](const std::string& name, const std::string& cfg, const std::function<void(TrainOptions&)>& tweak) {
    TrainOptions o;
    o.agent = "dreamerv3";
    o.scenario = scenario_file;
    o.agent_config = cfg;
    o.out = dir + "/" + name;
    o.progress = false;
    tweak(o);
    EXPECT_THROW(run_train(o), InputError) << name;
    EXPECT_FALSE(std::filesystem::exists(o.out + "/config.yaml")) << name;
  };
  refused("averaged-twice", dir + "/evaluated.yaml", [](TrainOptions& o) { o.eval_averaged = true; });
  refused("actor-twice", dir + "/scored.yaml", [](TrainOptions& o) { o.eval_actor = true; });
  std::ofstream(dir + "/no-average.yaml") << "evaluated_actor: averaged\n";
  refused("no-average", dir + "/no-average.yaml", [](TrainOptions&) {});
  std::ofstream(dir + "/unknown.yaml") << "actor_average_rate: 0.1\nevaluated_actor: mean\n";
  refused("unknown", dir + "/unknown.yaml", [](TrainOptions&) {});
}

TEST(Train, StochasticEvaluationIsLoggedBesideTheDeterministicOne) {
  const std::string dir = testing::temp_dir("train-stochastic");
  const std::string cfg = dir + "/sac.yaml";
  // no warm-up, so the stochastic policy is the actor's own noise from the first step
  std::ofstream(cfg) << "hidden_sizes: [16, 16]\nbatch_size: 16\nwarmup_steps: 0\nreplay_capacity: 1000\n";
  TrainOptions o;
  o.agent = "sac";
  o.scenario = testing::scenario_path("straight_net");
  o.density = 0.0;
  o.steps = 120;
  o.seed = 4;
  o.out = dir + "/run";
  o.agent_config = cfg;
  o.eval_every = 60;
  o.eval_episodes = 1;
  o.eval_stochastic = true;
  o.log_every = 60;
  o.progress = false;
  run_train(o);
  std::vector<double> det, sto;
  std::ifstream m(o.out + "/metrics.jsonl");
  for (std::string line; std::getline(m, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "eval") det.push_back(j["eval/steering_delta"].get<double>());
    if (j["type"] == "eval_stochastic") sto.push_back(j["eval_stochastic/steering_delta"].get<double>());
  }
  ASSERT_EQ(sto.size(), det.size());
  ASSERT_FALSE(sto.empty());
  // the sampled policy jitters its steering far more than the policy's mode
  for (size_t i = 0; i < sto.size(); ++i) EXPECT_GT(sto[i], det[i] + 0.05) << i;
  // eval --stochastic needs a checkpoint
  EvalOptions e;
  e.scenario = testing::scenario_path("straight_net");
  e.stochastic = true;
  e.progress = false;
  EXPECT_THROW(run_eval(e), InputError);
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

// The issue's "short training run on an easy scenario whose evaluation return beats a random
// policy". The scenario is scenarios/straight.yaml (the first block and a 40-80 m MetaDrive S block,
// about 110 m of route) without traffic and with a 300-step (30 s) horizon. The agent is DreamerV3
// at the `cpu` size with a short-run schedule: 16 x 32 batches, train ratio 64 (about 680 updates in
// 6,000 steps), world-model lr 3e-4 and a ten times slower actor (docs/world-model.md, "The driving
// test", has the measurements behind these choices). Short runs are not monotone: a policy that
// drives well can steer off the road an evaluation later, so the test takes the best of the twelve
// evaluations (every 500 steps, deterministic policy, ten fixed seeds). It must beat twice the
// random policy's return and the untrained agent's by the random policy's return, on the same seeds.
TEST(Train, DreamerV3LearnsToDriveOnStraightRoad) {
  model::apply_process_settings(model::ProcessSettings{});  // as `lidarad train` (--threads 1)
  const std::string dir = testing::temp_dir("learn-straight");
  const std::string scenario_file = short_straight_scenario(dir, "straight-short", 300);
  const std::string cfg = dir + "/dreamerv3.yaml";
  std::ofstream(cfg) << "batch: 16\nlength: 32\ntrain_ratio: 64\n"
                        "optimizer: {lr: 3.0e-4, warmup: 50, actor_lr_scale: 0.1}\n";
  constexpr int kEpisodes = 10;
  constexpr uint64_t kSeed = 1;

  // a uniform-random policy on the evaluation seeds
  EvalOptions random;
  random.policy = "random";
  random.scenario = scenario_file;
  random.episodes = kEpisodes;
  random.progress = false;
  const double random_return = run_eval(random).summary.reward.mean;

  // the same agent before any update (deterministic policy, same seeds)
  const auto spec = load_spec(scenario_file, std::nullopt);
  double untrained_return = 0.0;
  {
    auto agent = make_agent("dreamerv3", ObservationSpec::metadrive(), YAML::LoadFile(cfg), kSeed, "cpu");
    auto policy = agent_as_policy(agent.get());
    cosim::DrivingEnv env(make_provider(spec), cosim::EnvOptions{});
    untrained_return = evaluate(env, *policy, evaluation_seeds(spec, kEpisodes, std::nullopt)).summary.reward.mean;
  }

  TrainOptions o;
  o.agent = "dreamerv3";
  o.scenario = scenario_file;
  o.steps = 6000;
  o.seed = kSeed;
  o.out = dir + "/run";
  o.agent_config = cfg;
  o.eval_every = 500;
  o.eval_episodes = kEpisodes;
  o.checkpoint_every = 6000;
  o.progress = false;
  const auto trained = run_train(o);
  EXPECT_EQ(trained.skipped_updates, 0);

  std::vector<double> returns;
  std::ifstream m(o.out + "/metrics.jsonl");
  for (std::string line; std::getline(m, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["type"] == "eval") returns.push_back(j["eval/return"].get<double>());
  }
  ASSERT_GE(returns.size(), 10u);  // at the first episode end after every 500 steps, and at the end
  const double best = *std::max_element(returns.begin(), returns.end());
  std::cout << "straight road, " << kEpisodes << " evaluation episodes: random " << random_return << ", untrained "
            << untrained_return << ", after " << trained.updates << " updates:";
  for (double r : returns) std::cout << " " << r;
  std::cout << "\n";
  EXPECT_GT(best, 2.0 * random_return);
  EXPECT_GT(best, untrained_return + random_return);

  // `lidarad eval --checkpoint` on the saved agent reproduces the training's last evaluation
  EvalOptions again;
  again.scenario = scenario_file;
  again.episodes = kEpisodes;
  again.checkpoint = o.out;
  again.progress = false;
  EXPECT_NEAR(run_eval(again).summary.reward.mean, returns.back(), 1e-6);
}

}  // namespace
}  // namespace lidarad::apps
