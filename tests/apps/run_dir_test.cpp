// Tests apps/run_dir.cpp: the run-directory layout (RunDir: checkpoints written atomically, the
// latest pointer, pruning, resolving a --checkpoint argument), checkpoint checksums catch
// truncation, bit flips and missing files, and cutting a run's logs back to a checkpoint's step
// drops exactly what was written after it.
#include "apps/run_dir.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "support/test_paths.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void write_all(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

// the InputError message of verify_checksums(dir), or "" when it passes
std::string verify_error(const fs::path& dir) {
  try {
    verify_checksums(dir.string());
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// the InputError message of resolve_checkpoint(path), or "" when it resolves
std::string resolve_error(const std::string& path) {
  try {
    resolve_checkpoint(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunDirLayout, NamesEveryFileOfTheRun) {
  const RunDir run("runs/x");
  EXPECT_EQ(run.config(), "runs/x/config.yaml");
  EXPECT_EQ(run.metrics(), "runs/x/metrics.jsonl");
  EXPECT_EQ(run.episodes(), "runs/x/episodes.csv");
  EXPECT_EQ(run.summary(), "runs/x/summary.json");
  EXPECT_EQ(run.checkpoints(), "runs/x/checkpoints");
  EXPECT_EQ(run.checkpoint(2500), "runs/x/checkpoints/step_2500");
  EXPECT_EQ(run.eval_checkpoint(2500), "runs/x/checkpoints/eval_2500");
}

TEST(RunDirLayout, WriteCheckpointCompletesTheFolderMovesLatestAndKeepsTheNewest) {
  const std::string dir = testing::temp_dir("run_dir_layout");
  const RunDir run(dir);
  EXPECT_FALSE(run.holds_run());
  EXPECT_EQ(run.latest_checkpoint(), "");
  std::vector<std::string> filled_in;
  for (long long step : {100, 200, 300}) {
    const std::string out = run.write_checkpoint(step, [&](const std::string& tmp) {
      filled_in.push_back(tmp);
      // while it is being filled the folder is not the final one and latest does not name it
      EXPECT_NE(tmp, run.checkpoint(step));
      EXPECT_NE(run.latest_checkpoint(), run.checkpoint(step));
      write_all(fs::path(tmp) / "trainer.json", "{\"env_steps\": " + std::to_string(step) + "}\n");
      write_all(fs::path(tmp) / "agent" / "a.pt", std::string(100, static_cast<char>(step % 256)));
    });
    EXPECT_EQ(out, run.checkpoint(step));
    EXPECT_EQ(run.latest_checkpoint(), run.checkpoint(step));
    EXPECT_EQ(verify_error(out), "");  // the manifest was written and matches
    EXPECT_FALSE(fs::exists(filled_in.back()));  // the temporary folder was renamed
  }
  EXPECT_FALSE(fs::exists(run.checkpoint(100)));  // the two newest are kept
  EXPECT_TRUE(fs::exists(run.checkpoint(200)));
  EXPECT_EQ(read_all(fs::path(run.checkpoints()) / "latest"), "step_300\n");
  // a latest pointer naming a folder without trainer.json is no checkpoint
  fs::remove(fs::path(run.checkpoint(300)) / "trainer.json");
  EXPECT_EQ(run.latest_checkpoint(), "");
  fs::remove_all(dir);
}

// an evaluation's checkpoint is complete and checksummed like step_N, but it neither moves
// `latest` nor is pruned, and it does not count among the step_N folders that are kept
TEST(RunDirLayout, EvalCheckpointsAreKeptApartFromLatestAndPruning) {
  const std::string dir = testing::temp_dir("run_dir_eval_ck");
  const RunDir run(dir);
  write_all(run.config(), "train: {agent: sac}\n");
  auto fill = [](const std::string& tmp) { write_all(fs::path(tmp) / "trainer.json", "{}\n"); };
  for (long long step : {100, 200, 300}) {
    run.write_checkpoint(step, fill);
    EXPECT_EQ(run.write_eval_checkpoint(step + 5, fill), run.eval_checkpoint(step + 5));
    EXPECT_EQ(run.latest_checkpoint(), run.checkpoint(step));
  }
  for (long long step : {105, 205, 305}) {
    EXPECT_EQ(verify_error(run.eval_checkpoint(step)), "") << step;
    EXPECT_FALSE(fs::exists(run.eval_checkpoint(step) + ".tmp")) << step;
  }
  EXPECT_FALSE(fs::exists(run.checkpoint(100)));
  EXPECT_TRUE(fs::exists(run.checkpoint(200)));
  const CheckpointRef one = resolve_checkpoint(run.eval_checkpoint(105));
  EXPECT_EQ(one.checkpoint, run.eval_checkpoint(105));
  EXPECT_TRUE(fs::equivalent(one.run.config(), run.config()));
  fs::remove_all(dir);
}

TEST(RunDirLayout, ResolveCheckpointTakesARunOrOneOfItsCheckpointFolders) {
  const std::string dir = testing::temp_dir("run_dir_resolve");
  const RunDir run(dir);
  write_all(run.config(), "train: {agent: sac}\n");
  EXPECT_NE(resolve_error(dir).find("has no complete checkpoint yet"), std::string::npos) << resolve_error(dir);
  for (long long step : {10, 20}) {
    run.write_checkpoint(step, [&](const std::string& tmp) { write_all(fs::path(tmp) / "trainer.json", "{}\n"); });
  }
  const CheckpointRef latest = resolve_checkpoint(dir);
  EXPECT_EQ(latest.checkpoint, run.checkpoint(20));
  EXPECT_EQ(latest.run.config(), run.config());
  for (const std::string& given : {run.checkpoint(10), run.checkpoint(10) + "/"}) {
    const CheckpointRef one = resolve_checkpoint(given);
    EXPECT_EQ(one.checkpoint, given);
    EXPECT_TRUE(one.run.holds_run()) << given;
    EXPECT_TRUE(fs::equivalent(one.run.config(), run.config())) << given;
  }
  EXPECT_NE(resolve_error(dir + "/nothing").find("not a training run or checkpoint directory"), std::string::npos);
  // a checkpoint folder copied out of its run has no configuration to build the agent from
  const std::string lone = testing::temp_dir("run_dir_lone");
  fs::create_directories(fs::path(lone) / "checkpoints");
  fs::copy(run.checkpoint(10), fs::path(lone) / "checkpoints" / "step_10", fs::copy_options::recursive);
  EXPECT_NE(resolve_error(lone + "/checkpoints/step_10").find("missing (the checkpoint's run configuration)"), std::string::npos);
  fs::remove_all(dir);
  fs::remove_all(lone);
}

class RunDirChecksums : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::temp_dir("run_dir_checksums");
    ck_ = fs::path(dir_) / "step_100";
    std::string blob(5000, '\0');
    for (std::size_t i = 0; i < blob.size(); ++i) blob[i] = static_cast<char>((i * 131) % 251);
    write_all(ck_ / "agent" / "agent.pt", blob);
    write_all(ck_ / "trainer.json", "{\"env_steps\": 100}\n");
    write_checksums(ck_.string());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string dir_;
  fs::path ck_;
};

TEST_F(RunDirChecksums, AnIntactCheckpointPassesAndTheManifestListsEveryFile) {
  EXPECT_EQ(verify_error(ck_), "");
  const std::string manifest = read_all(ck_ / kChecksumFile);
  EXPECT_NE(manifest.find("\"agent/agent.pt\""), std::string::npos) << manifest;
  EXPECT_NE(manifest.find("\"trainer.json\""), std::string::npos) << manifest;
}

TEST_F(RunDirChecksums, EveryFlippedBitOfAFileIsDetected) {
  const fs::path f = ck_ / "agent" / "agent.pt";
  const std::string good = read_all(f);
  // every bit of the first 64 bytes and a spread of bits over the rest
  for (std::size_t bit = 0; bit < good.size() * 8; bit += (bit < 512 ? 1 : 97)) {
    std::string bad = good;
    bad[bit / 8] = static_cast<char>(bad[bit / 8] ^ (1 << (bit % 8)));
    write_all(f, bad);
    const std::string msg = verify_error(ck_);
    ASSERT_NE(msg.find(f.string() + ": checkpoint file damaged: CRC-32"), std::string::npos) << "bit " << bit << ": " << msg;
  }
  write_all(f, good);
  EXPECT_EQ(verify_error(ck_), "");
}

TEST_F(RunDirChecksums, TruncatedMissingAndUnlistedStatesAreRefused) {
  const fs::path f = ck_ / "agent" / "agent.pt";
  const std::string good = read_all(f);
  write_all(f, good.substr(0, good.size() / 2));
  EXPECT_NE(verify_error(ck_).find("2500 bytes, checksums.json says 5000 (truncated"), std::string::npos) << verify_error(ck_);
  fs::remove(f);
  EXPECT_NE(verify_error(ck_).find(f.string() + ": checkpoint file missing"), std::string::npos) << verify_error(ck_);
  write_all(f, good);
  write_all(ck_ / kChecksumFile, "{\"files\": {\"trainer.json\": ");
  EXPECT_NE(verify_error(ck_).find("checksums.json: damaged"), std::string::npos) << verify_error(ck_);
  fs::remove(ck_ / kChecksumFile);
  EXPECT_NE(verify_error(ck_).find("checksums.json: missing"), std::string::npos) << verify_error(ck_);
}

TEST(RunDirLogs, CutLogsAfterKeepsRecordsUpToTheStepAndDropsLaterAndHalfWrittenOnes) {
  const fs::path run = testing::temp_dir("run_dir_logs");
  write_all(run / "metrics.jsonl",
            "{\"type\":\"train\",\"env_step\":100,\"episodes\":2}\n"
            "{\"type\":\"eval\",\"env_step\":200,\"episodes\":20}\n"
            "{\"type\":\"train\",\"env_step\":200,\"episodes\":4}\n"
            "{\"type\":\"train\",\"env_step\":300,\"episodes\":6}\n"
            "{\"type\":\"train\",\"env_st");  // the kill came mid-line
  const std::string header = "env_step,seed,reward,success\n";
  write_all(run / "episodes.csv", header + "200,10000,1.5,1\n200,10001,0.5,0\n300,10000,2.5,1\n300,100");
  const LogCut cut = cut_logs_after(run.string(), 200);
  EXPECT_EQ(cut.metrics_records, 2);
  EXPECT_EQ(cut.episode_rows, 2);
  EXPECT_EQ(read_all(run / "metrics.jsonl"),
            "{\"type\":\"train\",\"env_step\":100,\"episodes\":2}\n"
            "{\"type\":\"eval\",\"env_step\":200,\"episodes\":20}\n"
            "{\"type\":\"train\",\"env_step\":200,\"episodes\":4}\n");
  EXPECT_EQ(read_all(run / "episodes.csv"), header + "200,10000,1.5,1\n200,10001,0.5,0\n");
  const LogCut again = cut_logs_after(run.string(), 200);  // nothing more to cut
  EXPECT_EQ(again.metrics_records, 0);
  EXPECT_EQ(again.episode_rows, 0);
  fs::remove_all(run);
}

}  // namespace
}  // namespace lidarad::apps
