// Run directories: runs/<name>/ with config.yaml, metrics.jsonl, episodes.csv, summary.json, and
// checkpoints/step_N/ folders (each with trainer.json, agent/ and checksums.json). RunDir owns the
// layout; `lidarad train`, `lidarad eval`, the checkpoint loader and the benchmarks go through it
// (analysis/rundir.py reads the same layout from Python).
#pragma once

#include <functional>
#include <string>

namespace lidarad::apps {

/// One run directory and the names of everything in it. Writing is atomic throughout: a file is
/// written beside its final name and renamed; a checkpoint folder is complete once its
/// checksums.json exists, and `checkpoints/latest` moves to it only after that.
///
///   config.yaml            the run's settings (train:, scenario:, agent:; eval runs: eval:)
///   metrics.jsonl          training runs: one JSON record per log line and evaluation
///   episodes.csv           one row per evaluation episode
///   summary.json           evaluation runs: the summary over episodes
///   checkpoints/latest     the name of the newest complete checkpoint folder
///   checkpoints/step_N/    trainer.json, agent/ (the agent's archives), checksums.json
///   checkpoints/eval_N/    as step_N: the agent an evaluation at env step N scored
///                          (train --keep-eval-checkpoints; never pruned, never `latest`)
class RunDir {
 public:
  explicit RunDir(std::string root) : root_(std::move(root)) {}

  const std::string& root() const { return root_; }
  std::string config() const;
  std::string metrics() const;
  std::string episodes() const;
  std::string summary() const;
  std::string checkpoints() const;
  /// checkpoints/step_N for env step N (whether or not it exists)
  std::string checkpoint(long long env_step) const;
  /// checkpoints/eval_N for env step N (whether or not it exists)
  std::string eval_checkpoint(long long env_step) const;

  /// Whether a run was started here (config.yaml exists).
  bool holds_run() const;
  /// The folder `checkpoints/latest` names, or "" when there is none or it has no trainer.json.
  std::string latest_checkpoint() const;

  /// Writes the checkpoint of env step N: `fill` writes the contents into a temporary folder
  /// (given as its argument), then the checksums are written, the folder is renamed to step_N and
  /// `latest` is moved to it; the `keep` newest checkpoint folders are kept, older ones removed.
  /// Returns the final folder.
  std::string write_checkpoint(long long env_step, const std::function<void(const std::string& dir)>& fill,
                               int keep = 2) const;
  /// Writes checkpoints/eval_N as write_checkpoint writes step_N (atomically, with checksums), but
  /// neither moves `latest` nor prunes: a record of the agent an evaluation scored, for `lidarad
  /// eval --checkpoint` and the probes. Returns the final folder.
  std::string write_eval_checkpoint(long long env_step, const std::function<void(const std::string& dir)>& fill) const;

 private:
  std::string root_;
};

/// What a --checkpoint argument names: a run directory (then its latest checkpoint) or one
/// checkpoint folder of a run (runs/NAME/checkpoints/step_N).
struct CheckpointRef {
  RunDir run;              ///< the run the checkpoint belongs to
  std::string checkpoint;  ///< the checkpoint folder
};

/// Resolves `path` as CheckpointRef describes. InputError when it is neither, when the run has no
/// complete checkpoint yet, or when the checkpoint's run has no config.yaml.
CheckpointRef resolve_checkpoint(const std::string& path);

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
