// Tests apps/run_dir.cpp: checkpoint checksums catch truncation, bit flips and missing files, and
// cutting a run's logs back to a checkpoint's step drops exactly what was written after it.
#include "apps/run_dir.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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
