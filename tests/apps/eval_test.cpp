// Tests apps/eval.cpp: `lidarad eval` writes its run directory; bad input writes nothing.
#include "apps/eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "apps/agent_factory.h"
#include "apps/agent_policy.h"
#include "apps/scenario_loader.h"
#include "apps/train.h"
#include "core/error.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

EvalOptions options(const std::string& out) {
  EvalOptions o;
  o.policy = "idm-mobil";
  o.scenario = testing::scenario_path("straight_net");
  o.episodes = 2;
  o.seed = 5;
  o.density = 0.1;
  o.out = out;
  o.progress = false;
  return o;
}

TEST(Eval, WritesConfigEpisodesAndSummary) {
  const std::string out = testing::temp_dir("eval") + "/run";
  const auto r = run_eval(options(out));
  ASSERT_EQ(r.episodes.size(), 2u);
  EXPECT_EQ(r.episodes[0].seed, 5u);
  EXPECT_EQ(r.episodes[1].seed, 6u);
  std::ifstream csv(out + "/episodes.csv");
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "seed,reward,success,route_completion,average_speed_kmh,steering_delta,acc_delta,length,termination");
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 2);
  std::ifstream js(out + "/summary.json");
  const auto j = nlohmann::json::parse(js);
  EXPECT_EQ(j["episodes"], 2);
  EXPECT_NEAR(j["reward"]["mean"].get<double>(), r.summary.reward.mean, 1e-9);
  ASSERT_TRUE(std::filesystem::exists(out + "/config.yaml"));
  // the density prints as given (--density 0.1), not as its 17-digit double
  const YAML::Node config = YAML::LoadFile(out + "/config.yaml");
  EXPECT_EQ(config["density"].Scalar(), "0.1");
  // a second evaluation into the same directory is refused
  EXPECT_THROW(run_eval(options(out)), InputError);
}

TEST(Eval, TraceHasOneRowPerStepThatMatchesTheEpisodes) {
  const std::string dir = testing::temp_dir("eval-trace");
  auto o = options("");
  o.trace = dir + "/trace.csv";
  const auto r = run_eval(o);
  std::ifstream csv(o.trace);
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("seed,step,x_m,y_m,heading_rad,speed_kmh,acc,steer,reward,route_completion,lane,termination,"
                         "du_acc,du_steer,obs0", 0), 0u);
  std::map<std::string, int> rows;
  std::map<std::string, double> reward;
  std::string last_reason;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 14u + 19u) << line;
    EXPECT_EQ(f[12], "0.00000");  // IDM+MOBIL has no latent residual
    EXPECT_EQ(f[13], "0.00000");
    rows[f[0]] += 1;
    reward[f[0]] += std::stod(f[8]);
    last_reason = f[11];
  }
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& e : r.episodes) {
    EXPECT_EQ(rows[std::to_string(e.seed)], e.length);
    EXPECT_NEAR(reward[std::to_string(e.seed)], e.reward, 1e-3);
  }
  EXPECT_EQ(last_reason, cosim::to_string(r.episodes.back().reason));
}

TEST(Eval, TrafficTraceListsTheVehiclesOfEveryStepOfTheTrace) {
  const std::string dir = testing::temp_dir("eval-traffic");
  auto o = options("");
  o.density = 0.3;
  o.trace = dir + "/trace.csv";
  o.trace_traffic = dir + "/traffic.csv";
  run_eval(o);
  std::set<std::pair<std::string, int>> steps;  // (seed, step) of the ego trace
  std::map<std::pair<std::string, int>, std::pair<double, double>> ego;
  {
    std::ifstream csv(o.trace);
    std::string line;
    std::getline(csv, line);
    while (std::getline(csv, line)) {
      std::stringstream ss(line);
      std::vector<std::string> f;
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      steps.insert({f[0], std::stoi(f[1])});
      ego[{f[0], std::stoi(f[1])}] = {std::stod(f[2]), std::stod(f[3])};
    }
  }
  std::ifstream csv(o.trace_traffic);
  std::string header, line;
  std::getline(csv, header);
  EXPECT_EQ(header, "seed,step,vehicle,x_m,y_m,heading_rad,speed_kmh,length_m,width_m");
  int rows = 0;
  std::set<int> vehicles;
  const double radius = cosim::EnvOptions{}.context_radius;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::vector<std::string> f;
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 9u) << line;
    const std::pair<std::string, int> key{f[0], std::stoi(f[1])};
    ASSERT_TRUE(steps.count(key)) << "a traffic row at a step the trace does not have: " << line;
    vehicles.insert(std::stoi(f[2]));
    const double dx = std::stod(f[3]) - ego[key].first, dy = std::stod(f[4]) - ego[key].second;
    EXPECT_LE(std::hypot(dx, dy), radius + 1e-3) << line;  // only what the env sees
    EXPECT_GE(std::stod(f[6]), 0.0) << line;
    EXPECT_GT(std::stod(f[7]), 0.0) << line;
    EXPECT_GT(std::stod(f[8]), 0.0) << line;
    ++rows;
  }
  EXPECT_GT(rows, 0);
  EXPECT_GE(vehicles.size(), 2u);
  std::filesystem::remove_all(dir);
}

TEST(Eval, BadInputWritesNothing) {
  const std::string root = testing::temp_dir("eval-bad");
  auto o = options(root + "/a");
  o.policy = "teleporter";
  EXPECT_THROW(run_eval(o), InputError);
  o = options(root + "/b");
  o.density = 1.5;
  EXPECT_THROW(run_eval(o), InputError);
  o = options(root + "/c");
  o.scenario = root + "/missing.yaml";
  EXPECT_THROW(run_eval(o), InputError);
  o = options(root + "/d");
  o.seed.reset();
  o.episodes = 50;  // more than the 20 evaluation seeds, without --seed
  EXPECT_THROW(run_eval(o), InputError);
  for (const char* d : {"a", "b", "c", "d"}) EXPECT_FALSE(std::filesystem::exists(root + "/" + d)) << d;
}

TEST(Eval, RandomPolicyIsSeeded) {
  const std::string root = testing::temp_dir("eval-random");
  auto o = options("");
  o.policy = "random";
  const auto a = run_eval(o);
  const auto b = run_eval(o);
  ASSERT_EQ(a.episodes.size(), b.episodes.size());
  for (size_t i = 0; i < a.episodes.size(); ++i) EXPECT_EQ(a.episodes[i].reward, b.episodes[i].reward);
}

std::vector<std::vector<std::string>> csv_rows(const std::string& path, std::string* header) {
  std::ifstream f(path);
  std::getline(f, *header);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(f, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

// a tiny DreamerV3 run's checkpoint evaluated with the latent and saliency traces: one row per
// decision (the reset observation and every later one), the observation the policy read, h_t of
// the model's width, non-negative saliency; a rule-based policy is refused before anything is written
TEST(Eval, LatentAndSaliencyTracesHaveOneRowPerDecision) {
  const std::string dir = testing::temp_dir("eval-diagnosis");
  const std::string cfg = dir + "/dreamerv3.yaml";
  std::ofstream(cfg) << "size: tiny\ndeter: 32\nhidden: 16\nunits: 16\nstoch: 4\nclasses: 4\nblocks: 8\n"
                        "batch: 4\nlength: 8\ntrain_ratio: 32\n";
  TrainOptions t;
  t.agent = "dreamerv3";
  t.scenario = testing::scenario_path("straight_net");
  t.density = 0.0;
  t.steps = 60;
  t.seed = 2;
  t.out = dir + "/run";
  t.agent_config = cfg;
  t.eval_every = 0;
  t.eval_episodes = 1;
  t.progress = false;
  run_train(t);

  auto o = options("");
  o.checkpoint = t.out;
  o.policy = "";
  o.episodes = 2;
  o.trace_obs = dir + "/obs.csv";
  o.trace_latent = dir + "/latent.csv";
  o.trace_saliency = dir + "/saliency.csv";
  const auto r = run_eval(o);
  size_t decisions = 0;
  for (const auto& e : r.episodes) decisions += static_cast<size_t>(e.length);

  std::string header;
  const auto latent = csv_rows(o.trace_latent, &header);
  EXPECT_EQ(header.rfind("seed,step,h0,h1,", 0), 0u) << header;
  EXPECT_NE(header.find(",h31"), std::string::npos);
  EXPECT_EQ(header.find(",h32"), std::string::npos);
  ASSERT_EQ(latent.size(), decisions);
  for (const auto& row : latent) EXPECT_EQ(row.size(), 2u + 32u);

  const auto saliency = csv_rows(o.trace_saliency, &header);
  EXPECT_EQ(header, trace_saliency_csv_header(259).substr(0, trace_saliency_csv_header(259).size() - 1));
  ASSERT_EQ(saliency.size(), decisions);
  const auto obs = csv_rows(o.trace_obs, &header);
  // trace-obs holds the reset observation and one per step; the last of each episode is never acted on
  ASSERT_EQ(obs.size(), decisions + r.episodes.size());
  std::map<std::pair<std::string, std::string>, const std::vector<std::string>*> obs_at;
  for (const auto& row : obs) obs_at[{row[0], row[1]}] = &row;
  int step0 = 0;
  for (const auto& row : saliency) {
    ASSERT_EQ(row.size(), 8u + 2u * 259u);
    if (row[1] == "0") ++step0;
    const auto it = obs_at.find({row[0], row[1]});
    ASSERT_NE(it, obs_at.end()) << "seed " << row[0] << " step " << row[1];
    for (size_t k = 0; k < 259; ++k) {
      EXPECT_NEAR(std::stod(row[8 + k]), std::stod((*it->second)[2 + k]), 1e-5) << "obs" << k;
      EXPECT_GE(std::stod(row[8 + 259 + k]), 0.0);
    }
  }
  EXPECT_EQ(step0, 2);

  auto idm = options("");
  idm.trace_saliency = dir + "/idm-saliency.csv";
  EXPECT_THROW(run_eval(idm), InputError);
  idm.trace_saliency.clear();
  idm.trace_latent = dir + "/idm-latent.csv";
  EXPECT_THROW(run_eval(idm), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/idm-saliency.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/idm-latent.csv"));
  std::filesystem::remove_all(dir);
}

// the trace carries the policy's latent residual: LIDAR-AD's du (its mode bounded by RAWM's max_residual),
// zeros for DreamerV3's absolute actions
TEST(Eval, TraceCarriesTheLatentResidualOfLidarAd) {
  const auto spec = load_spec(testing::scenario_path("straight_net"), 0.0);
  const auto seeds = evaluation_seeds(spec, 1, std::nullopt);
  const YAML::Node tiny = YAML::Load("{size: tiny, deter: 32, hidden: 16, units: 16, stoch: 4, classes: 4, blocks: 8}");
  for (const std::string name : {"lidar-ad", "dreamerv3"}) {
    SCOPED_TRACE(name);
    YAML::Node cfg = YAML::Clone(tiny);
    if (name == "lidar-ad") cfg["lidar_ad"]["rawm"]["max_residual"] = 0.25;
    auto agent = make_agent(name, ObservationSpec::metadrive(), cfg, 3, "cpu");
    auto policy = agent_as_policy(agent.get());  // the mode: du = max_residual * tanh(m), bounded
    cosim::DrivingEnv env(make_provider(spec), cosim::EnvOptions{});
    double largest = 0.0;
    int steps = 0;
    std::string rows;
    evaluate(env, *policy, seeds, {}, [&](const EvalStep& s) {
      largest = std::max({largest, std::abs(s.residual[0]), std::abs(s.residual[1])});
      if (++steps <= 30) rows += trace_csv_row(s);
    });
    if (name == "lidar-ad") {
      EXPECT_GT(largest, 0.0);
      EXPECT_LE(largest, 0.25 + 1e-6);
    } else {
      EXPECT_EQ(largest, 0.0);
    }
    // the rows written hold the same values: column 12 and 13 (du_acc, du_steer)
    std::stringstream ss(rows);
    std::string line;
    std::getline(ss, line);
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 14u + 19u);
    EXPECT_LE(std::abs(std::stod(f[12])), 0.25 + 1e-5);
  }
}

// a run folder whose config.yaml is malformed or lacks the agent: an InputError naming the file
TEST(Eval, BadCheckpointConfigIsAnInputError) {
  const std::string root = testing::temp_dir("eval-bad-config");
  auto message = [](const EvalOptions& o) {
    try {
      run_eval(o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no InputError");
  };
  auto o = options("");
  o.checkpoint = root + "/run";
  std::filesystem::create_directories(o.checkpoint + "/checkpoints/step_10");
  std::ofstream(o.checkpoint + "/checkpoints/step_10/trainer.json") << "{}\n";
  std::ofstream(o.checkpoint + "/checkpoints/latest") << "step_10\n";
  std::ofstream(o.checkpoint + "/config.yaml") << "train:\n  agent: [sac\n";
  EXPECT_NE(message(o).find(o.checkpoint + "/config.yaml:3: malformed YAML"), std::string::npos) << message(o);
  std::ofstream(o.checkpoint + "/config.yaml") << "train:\n  seed: 1\n";
  EXPECT_NE(message(o).find(o.checkpoint + "/config.yaml: expected train.agent, train.seed and train.device"), std::string::npos)
      << message(o);
  std::filesystem::remove_all(root);
}

}  // namespace
}  // namespace lidarad::apps
