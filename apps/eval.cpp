#include "apps/eval.h"

#include <chrono>
#include <memory>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#ifdef LIDARAD_WITH_MODEL
#include "apps/agent_policy.h"
#endif
#include "apps/bev_video.h"
#include "apps/run_dir.h"
#include "apps/scenario_loader.h"
#include "core/error.h"
#include "core/yaml_number.h"
#include "model/agent.h"

namespace lidarad::apps {

std::vector<uint64_t> evaluation_seeds(const cosim::ScenarioSpec& spec, int episodes, std::optional<uint64_t> seed) {
  if (episodes < 0) throw InputError("--episodes must be >= 1");
  std::vector<uint64_t> seeds;
  if (seed) {
    const int n = episodes > 0 ? episodes : static_cast<int>(spec.eval_seeds.size());
    constexpr uint64_t kMaxSumoSeed = 2147483647;  // SUMO reads --seed as a 32-bit int
    if (*seed > kMaxSumoSeed || static_cast<uint64_t>(n) > kMaxSumoSeed - *seed + 1)
      throw InputError("--seed " + std::to_string(*seed) + " with " + std::to_string(n) +
                       " episodes runs seeds past " + std::to_string(kMaxSumoSeed) +
                       ", the largest SUMO takes");
    for (int i = 0; i < n; ++i) seeds.push_back(*seed + static_cast<uint64_t>(i));
    return seeds;
  }
  const size_t n = episodes > 0 ? static_cast<size_t>(episodes) : spec.eval_seeds.size();
  if (n > spec.eval_seeds.size())
    throw InputError(spec.file + ": " + std::to_string(n) + " episodes asked for but the scenario lists " +
                     std::to_string(spec.eval_seeds.size()) + " evaluation seeds; give --seed S to use S, S+1, ...");
  seeds.assign(spec.eval_seeds.begin(), spec.eval_seeds.begin() + static_cast<long>(n));
  return seeds;
}

EvalResult evaluate(cosim::DrivingEnv& env, Policy& policy, const std::vector<uint64_t>& seeds,
                    const std::function<void(const cosim::EpisodeMetrics&, int)>& on_episode,
                    const std::function<void(const EvalStep&)>& on_step,
                    const std::function<void(uint64_t, const std::vector<float>&)>& on_reset) {
  EvalResult result;
  long long steps = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < seeds.size(); ++i) {
    auto obs = env.reset(seeds[i]);
    if (on_reset) on_reset(seeds[i], obs);
    policy.begin_episode(env);
    cosim::EpisodeMetricsAccumulator acc;
    acc.reset(seeds[i]);
    while (true) {
      const Action a = policy.act(env, obs);
      auto r = env.step(a);
      acc.add_step(env.state().last_action, r.reward, env.state().ego_speed);
      ++steps;
      if (on_step) on_step(EvalStep{seeds[i], &env.state(), &r, policy.residual()});
      obs = std::move(r.obs);
      if (r.terminated || r.truncated) {
        result.episodes.push_back(acc.finish(r.info.reason, r.info.route_completion));
        break;
      }
    }
    if (on_episode) on_episode(result.episodes.back(), static_cast<int>(i));
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.env_steps_per_second = secs > 0 ? steps / secs : 0.0;
  result.summary = cosim::summarise(result.episodes);
  return result;
}

std::string trace_csv_header() {
  std::string h = "seed,step,x_m,y_m,heading_rad,speed_kmh,acc,steer,reward,route_completion,lane,termination,du_acc,du_steer";
  for (int i = 0; i < 19; ++i) h += ",obs" + std::to_string(i);
  return h + "\n";
}

std::string trace_csv_row(const EvalStep& s) {
  const auto& st = *s.state;
  const auto& r = *s.result;
  char buf[512];
  std::snprintf(buf, sizeof(buf), "%llu,%d,%.4f,%.4f,%.5f,%.3f,%.4f,%.4f,%.5f,%.5f,%d,%s,%.5f,%.5f",
                static_cast<unsigned long long>(s.seed), r.info.step, st.ego_pose.x, st.ego_pose.y, st.ego_pose.heading,
                3.6 * st.ego_speed, st.last_action.acc, st.last_action.steer, r.reward, r.info.route_completion,
                r.info.current_lane, cosim::to_string(r.info.reason).c_str(), s.residual[0], s.residual[1]);
  std::string row = buf;
  for (size_t i = 0; i < 19 && i < r.obs.size(); ++i) {
    std::snprintf(buf, sizeof(buf), ",%.5f", r.obs[i]);
    row += buf;
  }
  return row + "\n";
}

std::string trace_traffic_csv_header() { return "seed,step,vehicle,x_m,y_m,heading_rad,speed_kmh,length_m,width_m\n"; }

std::string trace_traffic_csv_rows(const EvalStep& s) {
  std::string rows;
  char buf[256];
  for (const auto& v : s.state->vehicles) {
    std::snprintf(buf, sizeof(buf), "%llu,%d,%d,%.4f,%.4f,%.5f,%.3f,%.3f,%.3f\n", static_cast<unsigned long long>(s.seed),
                  s.result->info.step, v.handle.index, v.box.center.x(), v.box.center.y(), v.box.heading, 3.6 * v.speed,
                  v.box.length, v.box.width);
    rows += buf;
  }
  return rows;
}

std::string trace_obs_csv_row(uint64_t seed, int step, const std::vector<float>& obs) {
  std::string row = std::to_string(seed) + "," + std::to_string(step);
  char buf[32];
  for (const float v : obs) {
    std::snprintf(buf, sizeof(buf), ",%.9g", static_cast<double>(v));
    row += buf;
  }
  return row + "\n";
}

std::string trace_latent_csv_header(int latent_dim) {
  std::string h = "seed,step";
  for (int k = 0; k < latent_dim; ++k) h += ",h" + std::to_string(k);
  return h + "\n";
}

std::string trace_saliency_csv_header(int obs_dim) {
  std::string h = "seed,step,x_m,y_m,heading_rad,speed_kmh,acc,steer";
  for (int k = 0; k < obs_dim; ++k) h += ",obs" + std::to_string(k);
  for (int k = 0; k < obs_dim; ++k) h += ",sal" + std::to_string(k);
  return h + "\n";
}

namespace {

void append_values(std::string* row, const std::vector<float>& values) {
  char buf[32];
  for (const float v : values) {
    std::snprintf(buf, sizeof(buf), ",%.7g", static_cast<double>(v));
    *row += buf;
  }
}

// A learned policy whose agent is asked, before each decision, what the decision depends on
// (model::Agent::diagnose); keeps the rows of the latent and saliency CSVs until the caller
// writes them out. Step 0 is the reset observation.
class DiagnosingPolicy final : public Policy {
 public:
  DiagnosingPolicy(Policy& inner, bool latent, bool saliency) : inner_(inner), latent_(latent), saliency_(saliency) {}
  std::string name() const override { return inner_.name(); }
  void begin_episode(const cosim::DrivingEnv& env) override {
    inner_.begin_episode(env);
    step_ = 0;
  }
  Action act(const cosim::DrivingEnv& env, const std::vector<float>& obs) override {
    const model::ActDiagnosis d = inner_.agent()->diagnose(obs);
    const Action a = inner_.act(env, obs);
    const std::string key = std::to_string(env.seed()) + "," + std::to_string(step_);
    if (latent_) {
      latent_rows += key;
      append_values(&latent_rows, d.latent);
      latent_rows += "\n";
    }
    if (saliency_) {
      const auto& st = env.state();
      char buf[256];
      std::snprintf(buf, sizeof(buf), ",%.4f,%.4f,%.5f,%.3f,%.5f,%.5f", st.ego_pose.x, st.ego_pose.y, st.ego_pose.heading,
                    3.6 * st.ego_speed, a.acc, a.steer);
      saliency_rows += key + buf;
      append_values(&saliency_rows, obs);
      append_values(&saliency_rows, d.saliency);
      saliency_rows += "\n";
    }
    ++step_;
    return a;
  }
  model::Agent* agent() override { return inner_.agent(); }
  std::array<double, 2> residual() const override { return inner_.residual(); }

  std::string latent_rows, saliency_rows;  // of the running episode, taken by the caller

 private:
  Policy& inner_;
  bool latent_, saliency_;
  int step_ = 0;
};

}  // namespace

std::string episodes_csv(const std::vector<cosim::EpisodeMetrics>& episodes) {
  std::ostringstream os;
  os << "seed,reward,success,route_completion,average_speed_kmh,steering_delta,acc_delta,length,termination\n";
  char buf[512];
  for (const auto& e : episodes) {
    std::snprintf(buf, sizeof(buf), "%llu,%.6f,%d,%.6f,%.6f,%.6f,%.6f,%d,%s\n", e.seed, e.reward, e.success ? 1 : 0,
                  e.route_completion, e.average_speed_kmh, e.steering_delta, e.acc_delta, e.length,
                  cosim::to_string(e.reason).c_str());
    os << buf;
  }
  return os.str();
}

namespace {
nlohmann::json metric_json(const cosim::MetricSummary& m) { return {{"mean", m.mean}, {"std", m.std}}; }
}  // namespace

std::string summary_table(const cosim::EvaluationSummary& s) {
  std::ostringstream os;
  char buf[256];
  auto row = [&](const char* name, const cosim::MetricSummary& m, double scale, const char* unit) {
    std::snprintf(buf, sizeof(buf), "  %-26s %10.3f ± %-9.3f %s\n", name, m.mean * scale, m.std * scale, unit);
    os << buf;
  };
  os << "  metric                           mean ± std       (" << s.episodes << " episodes)\n";
  row("RW  reward", s.reward, 1.0, "");
  row("SR  success rate", s.success, 100.0, "%");
  row("RC  route completion", s.route_completion, 100.0, "%");
  row("AS  average speed", s.average_speed_kmh, 1.0, "km/h");
  row("SD  steering smoothness", s.steering_delta, 1.0, "|Δsteer|/step");
  row("LCD longitudinal smoothness", s.acc_delta, 1.0, "|Δacc|/step");
  row("    episode length", s.length, 1.0, "steps");
  return os.str();
}

EvalResult run_eval(const EvalOptions& o) {
  // validate everything before anything is written
  if (o.scenario.empty()) throw InputError("--scenario is required");
  if (o.stochastic && o.checkpoint.empty()) throw InputError("--stochastic needs --checkpoint (a learned policy)");
  if (o.averaged_actor && o.checkpoint.empty()) throw InputError("--averaged-actor needs --checkpoint (a learned policy)");
  if (o.actor && o.checkpoint.empty()) throw InputError("--actor needs --checkpoint (a learned policy)");
  if (o.actor && o.averaged_actor) throw InputError("--actor and --averaged-actor pick different actors; give one");
  const auto spec = load_spec(o.scenario, o.density);
  const auto seeds = evaluation_seeds(spec, o.episodes, o.seed);
  std::unique_ptr<Policy> policy;
  if (!o.checkpoint.empty()) {
#ifdef LIDARAD_WITH_MODEL
    policy = make_agent_policy(o.checkpoint, o.policy, o.stochastic,
                               o.averaged_actor ? WhichActor::averaged
                                                : (o.actor ? WhichActor::actor : WhichActor::evaluated));
#else
    throw InputError("--checkpoint " + o.checkpoint + ": this lidarad was built without the model library "
                     "(LIDARAD_BUILD_MODEL=OFF), so it cannot load agents");
#endif
  } else if (o.policy == "idm-mobil") {
    policy = std::make_unique<IdmMobilPolicy>();
  } else if (o.policy == "random") {
    policy = std::make_unique<RandomPolicy>(o.seed.value_or(0));
  } else {
    throw InputError("unknown policy '" + o.policy + "': expected idm-mobil or random (or --checkpoint DIR for a trained agent)");
  }
  if (!o.trace_latent.empty() || !o.trace_saliency.empty()) {
    model::Agent* agent = policy->agent();
    const auto support = agent ? agent->diagnosis_support() : model::DiagnosisSupport{};
    if (!o.trace_latent.empty() && !support.latent)
      throw InputError("--trace-latent needs a checkpoint of a world-model agent (dreamerv3, r2dreamer, lidar-ad*): policy '" +
                       policy->name() + "' has no latent state");
    if (!o.trace_saliency.empty() && !support.saliency)
      throw InputError("--trace-saliency needs a checkpoint of a world-model agent or SAC: policy '" + policy->name() +
                       "' gives no saliency");
  }
  if (o.map_cache < 0) throw InputError("--map-cache must be >= 0, got " + std::to_string(o.map_cache));
  auto provider = make_provider(spec, o.map_cache);
  cosim::DrivingEnv env(provider, o.env);
  if (!o.out.empty() && std::filesystem::exists(RunDir(o.out).summary()))
    throw InputError(o.out + " already holds an evaluation (summary.json); choose another --out or remove it");

  YAML::Node config;
  config["command"] = "eval";
  config["policy"] = policy->name();
  config["scenario"] = spec.file;
  config["density"] = YAML::Node(shortest_double(spec.density));  // 0.1, not 0.10000000000000001
  config["backend"] = cosim::to_string(o.env.backend);
  config["checkpoint"] = o.checkpoint;
  config["stochastic"] = o.stochastic;
  config["averaged_actor"] = o.averaged_actor;
  config["actor"] = o.actor;
  for (auto s : seeds) config["seeds"].push_back(s);
  if (!o.out.empty()) {
    std::ostringstream ys;
    ys << config;
    write_text_atomically(RunDir(o.out).config(), ys.str() + "\n");
  }

  std::vector<cosim::EpisodeMetrics> done;
  // the trace is appended one finished episode at a time (a crash keeps the episodes before it)
  std::ofstream trace;
  std::string episode_rows;
  std::function<void(const EvalStep&)> on_step;
  if (!o.trace.empty()) {
    trace.open(o.trace, std::ios::trunc);
    if (!trace) throw InputError(o.trace + ": cannot write the trace file");
    trace << trace_csv_header();
    on_step = [&episode_rows](const EvalStep& s) { episode_rows += trace_csv_row(s); };
  }
  std::ofstream trace_obs;
  std::string obs_rows;
  std::function<void(uint64_t, const std::vector<float>&)> on_reset;
  if (!o.trace_obs.empty()) {
    trace_obs.open(o.trace_obs, std::ios::trunc);
    if (!trace_obs) throw InputError(o.trace_obs + ": cannot write the observation trace file");
    trace_obs << "seed,step";
    for (int k = 0; k < env.observation_spec().dim(); ++k) trace_obs << ",obs" << k;
    trace_obs << "\n";
    on_reset = [&obs_rows](uint64_t seed, const std::vector<float>& obs) { obs_rows += trace_obs_csv_row(seed, 0, obs); };
    on_step = [&episode_rows, &obs_rows, rows = trace.is_open()](const EvalStep& s) {
      if (rows) episode_rows += trace_csv_row(s);
      obs_rows += trace_obs_csv_row(s.seed, s.result->info.step, s.result->obs);
    };
  }
  std::ofstream trace_traffic;
  std::string traffic_rows;
  if (!o.trace_traffic.empty()) {
    trace_traffic.open(o.trace_traffic, std::ios::trunc);
    if (!trace_traffic) throw InputError(o.trace_traffic + ": cannot write the traffic trace file");
    trace_traffic << trace_traffic_csv_header();
    on_step = [&traffic_rows, inner = on_step](const EvalStep& s) {
      if (inner) inner(s);
      traffic_rows += trace_traffic_csv_rows(s);
    };
  }
  // the bird's-eye video: a frame after each reset and after each step
  std::unique_ptr<BevVideo> video;
  if (!o.video.empty()) {
    BevOptions bev;
    bev.size_px = o.video_size;
    video = std::make_unique<BevVideo>(o.video, bev);
    double episode_return = 0.0;
    on_reset = [&env, &video, &episode_return, inner = on_reset](uint64_t seed, const std::vector<float>& obs) {
      if (inner) inner(seed, obs);
      episode_return = 0.0;
      video->add_frame(env, seed, 0, obs, 0.0, 0.0);
    };
    on_step = [&env, &video, &episode_return, inner = on_step](const EvalStep& s) {
      if (inner) inner(s);
      episode_return += s.result->reward;
      video->add_frame(env, s.seed, s.result->info.step, s.result->obs, s.result->reward, episode_return);
    };
  }
  // the latent and saliency traces: the agent's diagnosis before each decision
  std::ofstream trace_latent, trace_saliency;
  std::unique_ptr<DiagnosingPolicy> diagnosing;
  if (!o.trace_latent.empty() || !o.trace_saliency.empty()) {
    diagnosing = std::make_unique<DiagnosingPolicy>(*policy, !o.trace_latent.empty(), !o.trace_saliency.empty());
    if (!o.trace_latent.empty()) {
      trace_latent.open(o.trace_latent, std::ios::trunc);
      if (!trace_latent) throw InputError(o.trace_latent + ": cannot write the latent trace file");
      trace_latent << trace_latent_csv_header(policy->agent()->diagnosis_support().latent_dim);
    }
    if (!o.trace_saliency.empty()) {
      trace_saliency.open(o.trace_saliency, std::ios::trunc);
      if (!trace_saliency) throw InputError(o.trace_saliency + ": cannot write the saliency trace file");
      trace_saliency << trace_saliency_csv_header(env.observation_spec().dim());
    }
  }
  Policy& run_policy = diagnosing ? static_cast<Policy&>(*diagnosing) : *policy;
  const auto t0 = std::chrono::steady_clock::now();
  auto result = evaluate(env, run_policy, seeds, [&](const cosim::EpisodeMetrics& m, int i) {
    done.push_back(m);
    if (trace_latent.is_open()) {
      trace_latent << diagnosing->latent_rows << std::flush;
      diagnosing->latent_rows.clear();
    }
    if (trace_saliency.is_open()) {
      trace_saliency << diagnosing->saliency_rows << std::flush;
      diagnosing->saliency_rows.clear();
    }
    if (trace.is_open()) {
      trace << episode_rows << std::flush;
      episode_rows.clear();
    }
    if (trace_obs.is_open()) {
      trace_obs << obs_rows << std::flush;
      obs_rows.clear();
    }
    if (trace_traffic.is_open()) {
      trace_traffic << traffic_rows << std::flush;
      traffic_rows.clear();
    }
    if (!o.out.empty()) write_text_atomically(RunDir(o.out).episodes(), episodes_csv(done));
    if (o.progress) {
      const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double eta = secs / (i + 1) * (static_cast<double>(seeds.size()) - i - 1);
      std::printf("[%3d/%zu] seed %-6llu %-13s RW %8.2f  RC %5.1f%%  AS %5.1f km/h  len %4d  (ETA %.0f s)\n", i + 1,
                  seeds.size(), m.seed, cosim::to_string(m.reason).c_str(), m.reward, 100.0 * m.route_completion,
                  m.average_speed_kmh, m.length, eta);
      std::fflush(stdout);
    }
  }, on_step, on_reset);
  if (o.progress) {
    std::printf("\n%s: %s on %s (density %.2f, %s)\n%s", "summary", policy->name().c_str(), spec.name.c_str(), spec.density,
                cosim::to_string(o.env.backend).c_str(), summary_table(result.summary).c_str());
    std::printf("  env steps/s (incl. policy and resets): %.0f\n", result.env_steps_per_second);
  }
  if (!o.out.empty()) {
    const auto& s = result.summary;
    nlohmann::json j = {{"policy", policy->name()},
                        {"scenario", spec.name},
                        {"scenario_file", spec.file},
                        {"density", spec.density},
                        {"backend", cosim::to_string(o.env.backend)},
                        {"episodes", s.episodes},
                        {"env_steps_per_second", result.env_steps_per_second},
                        {"reward", metric_json(s.reward)},
                        {"success_rate", metric_json(s.success)},
                        {"route_completion", metric_json(s.route_completion)},
                        {"average_speed_kmh", metric_json(s.average_speed_kmh)},
                        {"steering_delta", metric_json(s.steering_delta)},
                        {"acc_delta", metric_json(s.acc_delta)},
                        {"length", metric_json(s.length)}};
    write_text_atomically(RunDir(o.out).summary(), j.dump(2) + "\n");
  }
  return result;
}

}  // namespace lidarad::apps
