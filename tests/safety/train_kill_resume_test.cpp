// `lidarad train` killed with SIGKILL (no handler runs, no checkpoint is written at the kill) and
// continued with --resume: each resume starts from the last complete checkpoint, and the run ends
// at the step count it was given, with every checkpoint readable and every log record written
// once (docs/safety.md).
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "support/test_paths.h"

namespace lidarad {
namespace {

namespace fs = std::filesystem;

/// Starts the lidarad program with `args`, its output into `log`; returns its pid.
pid_t start(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(LIDARAD_BIN));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(LIDARAD_BIN, argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The env step of the latest complete checkpoint of run `dir` (0 when there is none).
long long latest_step(const fs::path& dir) {
  std::ifstream in(dir / "checkpoints" / "latest");
  std::string name;
  if (!(in >> name)) return 0;
  std::ifstream t(dir / "checkpoints" / name / "trainer.json");
  if (!t) return 0;
  try {
    return nlohmann::json::parse(t).at("env_steps").get<long long>();
  } catch (const nlohmann::json::exception&) {
    return 0;
  }
}

/// The env step of the last complete train record of run `dir`'s metrics.jsonl (0 when none).
long long last_train_record(const fs::path& dir) {
  std::ifstream in(dir / "metrics.jsonl");
  long long step = 0;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line, nullptr, false);
    if (!j.is_discarded() && j.is_object() && j.value("type", "") == "train") step = j.value("env_step", 0LL);
  }
  return step;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

TEST(TrainKill, SigkillThenResumeContinuesFromTheLastCheckpointToTheGivenStepCount) {
#ifndef LIDARAD_WITH_MODEL
  GTEST_SKIP() << "built without the model library (LIDARAD_BUILD_MODEL=OFF): no lidarad train";
#else
  const fs::path dir = testing::temp_dir("train_kill");
  const fs::path run = dir / "run";
  const std::string log = (dir / "train.log").string();
  std::ofstream(dir / "sac.yaml") << "hidden_sizes: [32, 32]\nbatch_size: 32\nwarmup_steps: 100\nreplay_capacity: 5000\n";
  // episodes of 60 steps: checkpoints (written between episodes) every 100-120 steps
  const fs::path scenario = dir / "short.yaml";
  std::ofstream(scenario) << "name: short\nmap:\n  net: " << testing::net_path("straight")
                          << "\nroute:\n  from: east\ntraffic:\n  density: 0.0\ntask:\n  horizon: 60\n";
  constexpr long long kSteps = 1500;
  const std::vector<std::string> first = {
      "train", "--agent", "sac", "--scenario", scenario.string(), "--config",
      (dir / "sac.yaml").string(), "--steps", std::to_string(kSteps), "--checkpoint-every",
      "100", "--eval-every", "0", "--eval-episodes", "1", "--log-every", "100", "--out", run.string()};
  const std::vector<std::string> resume = {"train", "--resume", run.string()};

  // kill twice, each time once the run has written a checkpoint past the one it resumed from and
  // a train record after that checkpoint (checked with the process stopped, so the state the kill
  // leaves is the one checked, whatever the timing): the resume must cut that record
  long long resumed_from = 0;
  for (int kill_no = 0; kill_no < 2; ++kill_no) {
    const pid_t pid = start(kill_no == 0 ? first : resume, log);
    const auto t0 = std::chrono::steady_clock::now();
    auto ready = [&] { return latest_step(run) >= resumed_from + 200 && last_train_record(run) > latest_step(run); };
    for (;;) {
      int status = 0;
      ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the run ended before it was killed; log " << log;
      ASSERT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(300)) << "no checkpoint; log " << log;
      if (ready()) {
        ::kill(pid, SIGSTOP);
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the stop takes effect
        if (ready()) break;
        ::kill(pid, SIGCONT);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::kill(pid, SIGKILL);
    EXPECT_EQ(wait_exit(pid), 128 + SIGKILL);
    const long long at_kill = latest_step(run);
    EXPECT_GE(at_kill, resumed_from + 200);
    EXPECT_LT(at_kill, kSteps) << "log " << log;
    resumed_from = at_kill;
  }
  // the last resume runs to the end
  std::ofstream(log, std::ios::app) << "\n--- final resume ---\n";
  const pid_t pid = start(resume, log);
  ASSERT_EQ(wait_exit(pid), 0) << "log " << log;
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string final_part = text.substr(text.rfind("--- final resume ---"));
  EXPECT_NE(final_part.find("resumed " + (run / "checkpoints").string() + "/step_"), std::string::npos) << final_part;
  EXPECT_NE(final_part.find("at env step " + std::to_string(resumed_from)), std::string::npos) << final_part;
  EXPECT_EQ(latest_step(run), kSteps);
  // the logs hold each train record once: what a killed run wrote after its last checkpoint was
  // cut when it resumed (records at 100, 200, ..., 1500 steps; the episode counter never goes back)
  std::ifstream metrics(run / "metrics.jsonl");
  std::vector<long long> train_steps;
  long long last_episodes = 0;
  for (std::string line; std::getline(metrics, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.at("type") != "train") continue;
    train_steps.push_back(j.at("env_step").get<long long>());
    EXPECT_GE(j.at("episodes").get<long long>(), last_episodes) << line;
    last_episodes = j.at("episodes").get<long long>();
  }
  std::vector<long long> expected;
  for (long long s = 100; s <= kSteps; s += 100) expected.push_back(s);
  EXPECT_EQ(train_steps, expected);
  EXPECT_NE(text.find("[train] cut the logs back to env step"), std::string::npos) << "log " << log;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
#endif
}

}  // namespace
}  // namespace lidarad
