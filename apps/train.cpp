#include "apps/train.h"

#include "core/options_yaml.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <ctime>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <pthread.h>
#include <signal.h>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "apps/agent_factory.h"
#include "apps/agent_policy.h"
#include "apps/eval.h"
#include "apps/run_dir.h"
#include "apps/scenario_loader.h"
#include "core/error.h"
#include "core/yaml_number.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_stop_signal{0};
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

// Stop requests (SIGINT, SIGTERM), taken synchronously. The signals are blocked in the thread that
// runs the training, and so in every thread it starts (SUMO's, LibTorch's, OpenBLAS's), and polled
// between env steps with sigtimedwait: no handler interrupts a libsumo or LibTorch call, and no
// system call of another thread is cut short by the signal. (With only an asynchronous handler,
// SIGINT at a random moment ended 1 of 5 small runs and one 28k-step run with glibc's "free():
// invalid pointer" / "corrupted size vs. prev_size" abort before the checkpoint was written; the
// cause inside the libraries was not found.) The flag handler stays installed for threads that
// existed before the training started (a test's own thread, say), which may still take the signal.
class StopRequests {
 public:
  StopRequests() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &old_mask_);
    g_stop_signal = 0;
    old_int_ = std::signal(SIGINT, on_stop_signal);
    old_term_ = std::signal(SIGTERM, on_stop_signal);
  }
  ~StopRequests() {
    std::signal(SIGINT, old_int_);
    std::signal(SIGTERM, old_term_);
    pthread_sigmask(SIG_SETMASK, &old_mask_, nullptr);
  }
  StopRequests(const StopRequests&) = delete;
  StopRequests& operator=(const StopRequests&) = delete;

  /// Whether a stop was asked for (a pending signal is taken here; a system call, ~1 us).
  bool requested() {
    if (g_stop_signal == 0) {
      const timespec now{0, 0};
      const int sig = sigtimedwait(&set_, nullptr, &now);
      if (sig > 0) g_stop_signal = sig;
    }
    return g_stop_signal != 0;
  }

 private:
  sigset_t set_{}, old_mask_{};
  void (*old_int_)(int) = SIG_DFL;
  void (*old_term_)(int) = SIG_DFL;
};

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--:--";
  char buf[32];
  const long t = static_cast<long>(s);
  std::snprintf(buf, sizeof(buf), "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

// training state beside the agent's own checkpoint
struct TrainerState {
  long long env_steps = 0;
  long long episodes = 0;
  long long updates = 0;
  long long skipped = 0;
  long long next_eval = 0;
  long long next_checkpoint = 0;
  long long next_log = 0;
  std::string seed_rng;  // std::mt19937_64 textual state
};

nlohmann::json to_json(const TrainerState& s) {
  return {{"env_steps", s.env_steps}, {"episodes", s.episodes}, {"updates", s.updates}, {"skipped_updates", s.skipped},
          {"next_eval", s.next_eval}, {"next_checkpoint", s.next_checkpoint}, {"next_log", s.next_log},
          {"seed_rng", s.seed_rng}};
}

TrainerState trainer_from_json(const nlohmann::json& j) {
  TrainerState s;
  s.env_steps = j.at("env_steps");
  s.episodes = j.at("episodes");
  s.updates = j.at("updates");
  s.skipped = j.at("skipped_updates");
  s.next_eval = j.at("next_eval");
  s.next_checkpoint = j.at("next_checkpoint");
  s.next_log = j.at("next_log");
  s.seed_rng = j.at("seed_rng");
  return s;
}

// writes the agent and the trainer counters into a checkpoint folder
std::function<void(const std::string&)> checkpoint_contents(const model::Agent& agent, const TrainerState& st) {
  return [&agent, &st](const std::string& dir) {
    agent.save((fs::path(dir) / "agent").string());
    write_text_atomically((fs::path(dir) / "trainer.json").string(), to_json(st).dump(2) + "\n");
  };
}

void save_checkpoint(const RunDir& run, const model::Agent& agent, const TrainerState& st) {
  run.write_checkpoint(st.env_steps, checkpoint_contents(agent, st));
}

}  // namespace

TrainResult run_train(const TrainOptions& given) {
  StopRequests stop;  // first: the threads the env and the agent start inherit the blocked signals
  TrainOptions o = given;
  YAML::Node stored;
  if (!o.resume.empty()) {
    // a resumed run takes its settings from its own config.yaml; --steps may extend it
    const RunDir resumed(o.resume);
    const fs::path cfg = resumed.config();
    if (!resumed.holds_run()) throw InputError(o.resume + ": not a training run (no config.yaml)");
    try {
      stored = YAML::LoadFile(cfg.string());
      read_options(stored["train"], cfg.string() + ": train", &o);
    } catch (const YAML::Exception& e) {
      throw InputError(at_location(cfg.string(), e.mark.line + 1, "malformed YAML: " + e.msg));
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    o.out = o.resume;
    if (given.steps_given) o.steps = given.steps;
  }
  // validate everything before anything is written
  const auto names = agent_names();
  if (std::find(names.begin(), names.end(), o.agent) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError("unknown agent '" + o.agent + "' (expected one of: " + list + ")");
  }
  if (o.scenario.empty()) throw InputError("--scenario is required");
  if (o.out.empty()) throw InputError("--out is required (e.g. runs/NAME)");
  if (o.steps < 1) throw InputError("--steps must be >= 1");
  if (o.eval_every < 0 || o.checkpoint_every < 1 || o.log_every < 1 || o.eval_episodes < 1)
    throw InputError("--eval-every must be >= 0 and --checkpoint-every, --log-every, --eval-episodes >= 1");
  const auto spec = load_spec(o.scenario, o.density);
  YAML::Node agent_config;
  if (!stored.IsNull() && stored["agent"]) {
    agent_config = stored["agent"];
  } else if (!o.agent_config.empty()) {
    agent_config = load_agent_config(o.agent_config);
  }
  const RunDir run(o.out);
  if (o.resume.empty() && run.holds_run())
    throw InputError(o.out + " already holds a run; use --resume " + o.out + " to continue it or choose another --out");
  const auto eval_seeds = evaluation_seeds(spec, std::min<int>(o.eval_episodes, static_cast<int>(spec.eval_seeds.size())), std::nullopt);
  auto provider = make_provider(spec);
  cosim::DrivingEnv env(provider, o.env);
  auto agent = make_agent(o.agent, env.observation_spec(), agent_config, o.seed, o.device);
  if (o.eval_averaged && !agent->supports_averaged_actor())
    throw InputError("--eval-averaged: the '" + o.agent + "' agent keeps no averaged actor (give a world model "
                     "actor_average_rate > 0 in --config)");
  if (o.eval_averaged && agent->evaluates_averaged_actor())
    throw InputError("--eval-averaged: the evaluation already acts with the averaged actor (evaluated_actor: averaged "
                     "in --config); --eval-actor scores the actor itself");
  if (o.eval_actor && !agent->evaluates_averaged_actor())
    throw InputError("--eval-actor: the evaluation already acts with the '" + o.agent + "' agent's actor (only a world "
                     "model with evaluated_actor: averaged in --config evaluates another)");
  const YAML::Node resolved = resolved_agent_config(o.agent, agent_config, o.seed, o.device);

  TrainerState st;
  std::mt19937_64 seed_rng(o.seed);
  if (!o.resume.empty()) {
    const std::string ck = run.latest_checkpoint();
    if (ck.empty()) throw InputError(o.out + ": no complete checkpoint to resume from");
    load_agent_checkpoint(agent.get(), ck);  // checks the checksums first
    std::ifstream in(fs::path(ck) / "trainer.json");
    try {
      st = trainer_from_json(nlohmann::json::parse(in));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(ck + "/trainer.json: not a trainer state: " + e.what());
    }
    std::istringstream rs(st.seed_rng);
    rs >> seed_rng;
    // what the killed run logged after this checkpoint is logged again from here
    const LogCut cut = cut_logs_after(o.out, st.env_steps);
    if (o.progress) {
      std::printf("[train] resumed %s at env step %lld (%lld episodes)\n", ck.c_str(), st.env_steps, st.episodes);
      if (cut.metrics_records > 0 || cut.episode_rows > 0)
        std::printf("[train] cut the logs back to env step %lld: %d metrics.jsonl records and %d episodes.csv rows written after it\n",
                    st.env_steps, cut.metrics_records, cut.episode_rows);
    }
  } else {
    st.next_eval = o.eval_every > 0 ? o.eval_every : o.steps;
    st.next_checkpoint = o.checkpoint_every;
    st.next_log = o.log_every;
    YAML::Node config;
    TrainOptions stored_options = o;
    stored_options.scenario = fs::absolute(o.scenario).string();
    config["train"] = options_to_yaml(stored_options);
    config["scenario"]["name"] = spec.name;
    config["scenario"]["density"] = YAML::Node(shortest_double(spec.density));  // 0.1, not 0.10000000000000001
    config["scenario"]["horizon"] = spec.horizon;
    config["agent"] = resolved;
    std::ostringstream ys;
    ys << config;
    write_text_atomically(run.config(), ys.str() + "\n");
  }
  // the seed generator's state into the counters a checkpoint stores
  auto record_seed_rng = [&]() {
    std::ostringstream rs;
    rs << seed_rng;
    st.seed_rng = rs.str();
  };
  // the step of the next periodic checkpoint, past the one being written, so that a checkpoint
  // stores it (a resumed run would otherwise write another at its first episode end)
  auto advance_next_checkpoint = [&]() {
    while (st.next_checkpoint <= st.env_steps) st.next_checkpoint += o.checkpoint_every;
  };


  std::ofstream metrics(run.metrics(), std::ios::app);
  const fs::path episodes_path = run.episodes();
  if (!fs::exists(episodes_path))
    write_text_atomically(episodes_path.string(),
                          "env_step,seed,reward,success,route_completion,average_speed_kmh,steering_delta,acc_delta,length,termination\n");

  TrainResult result;
  std::deque<double> recent_returns, recent_success;
  std::map<std::string, std::pair<double, int>> loss_sums;
  const auto t_start = std::chrono::steady_clock::now();
  auto t_log = t_start;
  long long steps_at_log = st.env_steps, updates_at_log = st.updates;
  double sec_per_step = 0.0;  // seconds per env step, EMA over the progress lines (for the ETA)

  // one metrics.jsonl record of an evaluation summary: type `type`, keys "<type>/return", ...
  auto eval_record = [&st](const std::string& type, const cosim::EvaluationSummary& s) {
    return nlohmann::json{{"type", type}, {"env_step", st.env_steps}, {"episodes", s.episodes},
                          {type + "/return", s.reward.mean}, {type + "/return_std", s.reward.std},
                          {type + "/success_rate", s.success.mean}, {type + "/route_completion", s.route_completion.mean},
                          {type + "/average_speed_kmh", s.average_speed_kmh.mean},
                          {type + "/steering_delta", s.steering_delta.mean}, {type + "/acc_delta", s.acc_delta.mean}};
  };
  auto run_evaluation = [&]() {
    const auto policy = agent_as_policy(agent.get());
    const auto r = evaluate(env, *policy, eval_seeds);
    std::ofstream csv(episodes_path, std::ios::app);
    for (const auto& e : r.episodes) {
      const std::string row = episodes_csv({e});
      csv << st.env_steps << "," << row.substr(row.find('\n') + 1);
    }
    csv.flush();
    const auto& s = r.summary;
    metrics << eval_record("eval", s).dump() << "\n";
    metrics.flush();
    result.last_eval_return = s.reward.mean;
    result.last_eval_success = s.success.mean;
    // a diagnostic evaluation of another policy of the agent on the same seeds (metrics only)
    auto extra_evaluation = [&](const std::string& type, const char* what, bool explore, WhichActor which) {
      const auto policy_x = agent_as_policy(agent.get(), explore, which);
      const auto rx = evaluate(env, *policy_x, eval_seeds).summary;
      metrics << eval_record(type, rx).dump() << "\n";
      metrics.flush();
      if (o.progress)
        std::printf("[eval ] step %lld, %s: return %.2f  SR %.0f%%  RC %.1f%%  AS %.1f km/h\n", st.env_steps, what,
                    rx.reward.mean, 100.0 * rx.success.mean, 100.0 * rx.route_completion.mean, rx.average_speed_kmh.mean);
    };
    if (o.eval_stochastic) extra_evaluation("eval_stochastic", "stochastic policy", true, WhichActor::actor);
    if (o.eval_averaged) extra_evaluation("eval_averaged", "averaged actor", false, WhichActor::averaged);
    if (o.eval_actor) extra_evaluation("eval_actor", "actor", false, WhichActor::actor);
    if (o.progress)
      std::printf("[eval ] step %lld: return %.2f ± %.2f  SR %.0f%%  RC %.1f%%  (%d episodes)\n", st.env_steps, s.reward.mean,
                  s.reward.std, 100.0 * s.success.mean, 100.0 * s.route_completion.mean, s.episodes);
  };

  while (st.env_steps < o.steps && !stop.requested()) {
    // one training episode on a training seed
    const uint64_t ep_seed = spec.train_seed_start + std::uniform_int_distribution<uint64_t>(0, spec.train_seed_count - 1)(seed_rng);
    auto obs = env.reset(ep_seed);
    agent->begin_episode();
    double ep_return = 0.0;
    bool ep_success = false;
    while (st.env_steps < o.steps && !stop.requested()) {
      model::ActOutput act = agent->act(obs, true);
      if (!act.action.is_finite()) {
        ++st.skipped;  // a non-finite action never reaches the env or the replay
        act = model::ActOutput{};
      }
      auto r = env.step(act.action);
      ++st.env_steps;
      ep_return += r.reward;
      model::Transition tr;
      tr.obs = std::move(obs);
      tr.act = act;
      tr.reward = r.reward;
      tr.next_obs = r.obs;
      tr.terminated = r.terminated;
      tr.truncated = r.truncated;
      agent->observe(tr);
      const auto u = agent->update();
      st.updates += u.num_updates;
      st.skipped += u.num_skipped_nonfinite;
      for (const auto& m : u.metrics) {
        auto& acc = loss_sums[m.name];
        acc.first += m.value;
        acc.second += 1;
      }
      obs = std::move(r.obs);
      if (st.env_steps >= st.next_log) {
        const auto now = std::chrono::steady_clock::now();
        const double dt = std::chrono::duration<double>(now - t_log).count();
        const double sps = dt > 0 ? (st.env_steps - steps_at_log) / dt : 0.0;
        const double ups = dt > 0 ? (st.updates - updates_at_log) / dt : 0.0;
        nlohmann::json j = {{"type", "train"}, {"env_step", st.env_steps}, {"episodes", st.episodes},
                            {"updates", st.updates}, {"skipped_updates", st.skipped},
                            {"env_steps_per_second", sps}, {"updates_per_second", ups}};
        double mean_ret = 0.0, mean_sr = 0.0;
        for (double v : recent_returns) mean_ret += v;
        for (double v : recent_success) mean_sr += v;
        if (!recent_returns.empty()) {
          mean_ret /= static_cast<double>(recent_returns.size());
          mean_sr /= static_cast<double>(recent_success.size());
          j["train/return"] = mean_ret;
          j["train/success_rate"] = mean_sr;
        }
        for (const auto& [name, acc] : loss_sums) j[name] = acc.first / std::max(1, acc.second);
        loss_sums.clear();
        metrics << j.dump() << "\n";
        metrics.flush();
        if (o.progress) {
          // the ETA follows the recent time per step (an EMA over progress lines, half weight on
          // the latest): the rate since the start counts the fast warm-up steps and made the ETA
          // many times too short once updates began
          if (sps > 0) sec_per_step = sec_per_step > 0 ? 0.5 * sec_per_step + 0.5 / sps : 1.0 / sps;
          std::printf("[train] step %lld/%lld (%.0f%%)  ep %lld  return(20) %.1f  SR(20) %.0f%%  %.0f steps/s  %.2f upd/s  ETA %s\n",
                      st.env_steps, o.steps, 100.0 * st.env_steps / o.steps, st.episodes, mean_ret, 100.0 * mean_sr, sps, ups,
                      format_duration(sec_per_step > 0 ? (o.steps - st.env_steps) * sec_per_step : -1).c_str());
          std::fflush(stdout);
        }
        t_log = now;
        steps_at_log = st.env_steps;
        updates_at_log = st.updates;
        st.next_log += o.log_every;
      }
      if (r.terminated || r.truncated) {
        ep_success = r.info.success;
        break;
      }
    }
    ++st.episodes;
    recent_returns.push_back(ep_return);
    recent_success.push_back(ep_success ? 1.0 : 0.0);
    if (recent_returns.size() > 20) {
      recent_returns.pop_front();
      recent_success.pop_front();
    }
    // evaluations and checkpoints happen between episodes; a stop signal skips the evaluation
    // (minutes of episodes) and goes straight to the checkpoint
    if (st.env_steps >= st.next_eval && st.env_steps < o.steps && !stop.requested()) {
      run_evaluation();
      st.next_eval += o.eval_every > 0 ? o.eval_every : o.steps;
      if (o.keep_eval_checkpoints) {
        record_seed_rng();
        run.write_eval_checkpoint(st.env_steps, checkpoint_contents(*agent, st));
      }
    }
    if (st.env_steps >= st.next_checkpoint || stop.requested()) {
      record_seed_rng();
      advance_next_checkpoint();
      save_checkpoint(run, *agent, st);
    }
  }
  result.interrupted = stop.requested();
  if (!result.interrupted) run_evaluation();
  record_seed_rng();
  advance_next_checkpoint();
  save_checkpoint(run, *agent, st);
  if (!result.interrupted && o.keep_eval_checkpoints) run.write_eval_checkpoint(st.env_steps, checkpoint_contents(*agent, st));
  if (o.progress && result.interrupted)
    std::printf("[train] interrupted at env step %lld: checkpoint written; continue with --resume %s\n", st.env_steps, o.out.c_str());
  result.env_steps = st.env_steps;
  result.episodes = st.episodes;
  result.updates = st.updates;
  result.skipped_updates = st.skipped;
  return result;
}

}  // namespace lidarad::apps
