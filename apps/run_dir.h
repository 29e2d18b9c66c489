// Run directories: runs/<name>/ with config.yaml, metrics.jsonl, episodes.csv, summary.json, and
// checkpoints/step_N/ folders (each with trainer.json, agent/ and checksums.json).
#pragma once

#include <string>

namespace lidarad::apps {

/// Writes `content` to `path` atomically (temporary file + rename), creating parent folders.
void write_text_atomically(const std::string& path, const std::string& content);

/// Name of the manifest that write_checksums puts in a checkpoint folder.
inline constexpr const char* kChecksumFile = "checksums.json";

/// Writes `dir`/checksums.json: the size in bytes and the CRC-32 (zlib) of every regular file
/// under `dir` (recursively, by path relative to `dir`), atomically. Called on a checkpoint
/// folder once everything else in it is written.
void write_checksums(const std::string& dir);

/// Checks every file listed in `dir`/checksums.json against its size and CRC-32, and that no
/// listed file is missing, before anything of the checkpoint is loaded: a truncated, bit-flipped
/// or half-copied checkpoint is an InputError naming the file (LibTorch's archive reader checks
/// the zip structure, not the tensor bytes, so a flipped bit would otherwise load as a silently
/// different model). A folder without the manifest is refused too.
void verify_checksums(const std::string& dir);

/// What cut_logs_after removed.
struct LogCut {
  int metrics_records = 0;  ///< metrics.jsonl lines dropped (env_step > the step, or unreadable)
  int episode_rows = 0;     ///< episodes.csv rows dropped (env_step > the step, or unreadable)
};

/// Cuts the run's metrics.jsonl and episodes.csv back to `env_step` (each rewritten atomically):
/// records with a larger env_step, and a half-written last line, are what a run killed after
/// its last checkpoint had flushed; a run resumed from that checkpoint writes them again.
LogCut cut_logs_after(const std::string& run_dir, long long env_step);

}  // namespace lidarad::apps
