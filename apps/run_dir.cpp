#include "apps/run_dir.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace lidarad::apps {
namespace {

namespace fs = std::filesystem;

struct FileSum {
  std::uintmax_t size = 0;
  uint32_t crc32 = 0;
};

// size and CRC-32 of a file, read in 1 MiB blocks
FileSum file_sum(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot read checkpoint file");
  FileSum s;
  uLong crc = ::crc32(0L, Z_NULL, 0);
  std::vector<char> buf(1 << 20);
  while (in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(buf.data()), static_cast<uInt>(n));
    s.size += static_cast<std::uintmax_t>(n);
  }
  s.crc32 = static_cast<uint32_t>(crc);
  return s;
}

std::string hex32(uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof(b), "%08x", v);
  return b;
}

// the env_step of one metrics.jsonl line; false when the line is not a complete record
bool metrics_step(const std::string& line, long long* step) {
  const auto j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("env_step") || !j["env_step"].is_number_integer()) return false;
  *step = j["env_step"].get<long long>();
  return true;
}

// the env_step of one episodes.csv row (its first column); false when the row is incomplete
bool episodes_step(const std::string& line, long long* step, std::size_t columns) {
  if (static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1 != columns) return false;
  try {
    std::size_t used = 0;
    *step = std::stoll(line, &used);
    return used == line.find(',');
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

void write_text_atomically(const std::string& path, const std::string& content) {
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << content;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) throw std::runtime_error("cannot rename " + tmp + " to " + path + ": " + ec.message());
}

void write_checksums(const std::string& dir) {
  std::map<std::string, FileSum> sums;  // sorted: the manifest is the same for the same files
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).generic_string();
    if (rel == kChecksumFile) continue;
    sums[rel] = file_sum(e.path());
  }
  nlohmann::json files = nlohmann::json::object();
  for (const auto& [rel, s] : sums) files[rel] = {{"bytes", s.size}, {"crc32", hex32(s.crc32)}};
  const nlohmann::json manifest = {{"algorithm", "crc32 (zlib)"}, {"files", files}};
  write_text_atomically((fs::path(dir) / kChecksumFile).string(), manifest.dump(2) + "\n");
}

void verify_checksums(const std::string& dir) {
  const fs::path manifest_path = fs::path(dir) / kChecksumFile;
  std::ifstream in(manifest_path);
  if (!in)
    throw InputError(manifest_path.string() +
                     ": missing (a checkpoint without checksums: written by a lidarad older than checksums, "
                     "or not a complete checkpoint)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto manifest = nlohmann::json::parse(text, nullptr, false);
  if (manifest.is_discarded() || !manifest.is_object() || !manifest.contains("files") || !manifest["files"].is_object() ||
      manifest["files"].empty())
    throw InputError(manifest_path.string() + ": damaged (expected a JSON object with a non-empty \"files\" map)");
  for (const auto& [rel, want] : manifest["files"].items()) {
    const fs::path p = fs::path(dir) / rel;
    if (!want.is_object() || !want.contains("bytes") || !want.contains("crc32") || !want["bytes"].is_number_unsigned() ||
        !want["crc32"].is_string())
      throw InputError(manifest_path.string() + ": damaged entry for '" + rel + "'");
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) throw InputError(p.string() + ": checkpoint file missing (listed in " + kChecksumFile + ")");
    const FileSum got = file_sum(p);
    const auto bytes = want["bytes"].get<std::uintmax_t>();
    if (got.size != bytes)
      throw InputError(p.string() + ": checkpoint file damaged: " + std::to_string(got.size) + " bytes, " + kChecksumFile +
                       " says " + std::to_string(bytes) + " (truncated or overwritten)");
    if (hex32(got.crc32) != want["crc32"].get<std::string>())
      throw InputError(p.string() + ": checkpoint file damaged: CRC-32 " + hex32(got.crc32) + ", " + kChecksumFile + " says " +
                       want["crc32"].get<std::string>());
  }
}

std::string RunDir::config() const { return (fs::path(root_) / "config.yaml").string(); }
std::string RunDir::metrics() const { return (fs::path(root_) / "metrics.jsonl").string(); }
std::string RunDir::episodes() const { return (fs::path(root_) / "episodes.csv").string(); }
std::string RunDir::summary() const { return (fs::path(root_) / "summary.json").string(); }
std::string RunDir::checkpoints() const { return (fs::path(root_) / "checkpoints").string(); }
std::string RunDir::checkpoint(long long env_step) const {
  return (fs::path(checkpoints()) / ("step_" + std::to_string(env_step))).string();
}

bool RunDir::holds_run() const { return fs::exists(config()); }

std::string RunDir::latest_checkpoint() const {
  std::ifstream in(fs::path(checkpoints()) / "latest");
  std::string name;
  if (!(in >> name)) return "";
  const fs::path dir = fs::path(checkpoints()) / name;
  return fs::exists(dir / "trainer.json") ? dir.string() : "";
}

std::string RunDir::eval_checkpoint(long long env_step) const {
  return (fs::path(checkpoints()) / ("eval_" + std::to_string(env_step))).string();
}

namespace {

// fills final_dir's temporary twin, writes its checksums, then renames it into place
void write_folder_atomically(const fs::path& final_dir, const std::function<void(const std::string&)>& fill) {
  const fs::path tmp = final_dir.parent_path() / (final_dir.filename().string() + ".tmp");
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  fill(tmp.string());
  write_checksums(tmp.string());  // last: a folder with a complete manifest is a complete checkpoint
  fs::remove_all(final_dir);
  fs::rename(tmp, final_dir);
}

}  // namespace

std::string RunDir::write_eval_checkpoint(long long env_step, const std::function<void(const std::string&)>& fill) const {
  const fs::path final_dir = eval_checkpoint(env_step);
  write_folder_atomically(final_dir, fill);
  return final_dir.string();
}

std::string RunDir::write_checkpoint(long long env_step, const std::function<void(const std::string&)>& fill,
                                     int keep) const {
  const fs::path root = checkpoints();
  const fs::path final_dir = checkpoint(env_step);
  write_folder_atomically(final_dir, fill);
  // the pointer to the newest complete checkpoint moves last, atomically
  write_text_atomically((root / "latest").string(), final_dir.filename().string() + "\n");
  std::vector<std::pair<long long, fs::path>> all;
  for (const auto& e : fs::directory_iterator(root)) {
    const auto fn = e.path().filename().string();
    if (e.is_directory() && fn.rfind("step_", 0) == 0 && fn.find(".tmp") == std::string::npos)
      all.emplace_back(std::stoll(fn.substr(5)), e.path());
  }
  std::sort(all.begin(), all.end());
  for (size_t i = 0; i + static_cast<size_t>(std::max(keep, 1)) < all.size(); ++i) fs::remove_all(all[i].second);
  return final_dir.string();
}

CheckpointRef resolve_checkpoint(const std::string& path) {
  const RunDir as_run(path);
  if (as_run.holds_run()) {
    const std::string ck = as_run.latest_checkpoint();
    if (ck.empty()) throw InputError(path + ": the run has no complete checkpoint yet");
    return {as_run, ck};
  }
  if (!fs::exists(fs::path(path) / "trainer.json"))
    throw InputError(path + ": not a training run or checkpoint directory (no config.yaml or trainer.json)");
  // runs/NAME/checkpoints/step_N: the run is two levels up
  fs::path folder = fs::path(path).lexically_normal();
  if (folder.filename().empty()) folder = folder.parent_path();  // "…/step_N/"
  const RunDir run(folder.parent_path().parent_path().string());
  if (!run.holds_run()) throw InputError(run.config() + ": missing (the checkpoint's run configuration)");
  return {run, path};
}

LogCut cut_logs_after(const std::string& run_dir, long long env_step) {
  LogCut cut;
  const fs::path metrics = RunDir(run_dir).metrics();
  if (fs::exists(metrics)) {
    std::ifstream in(metrics);
    std::ostringstream kept;
    for (std::string line; std::getline(in, line);) {
      long long step = 0;
      if (metrics_step(line, &step) && step <= env_step) {
        kept << line << "\n";
      } else {
        ++cut.metrics_records;
      }
    }
    if (cut.metrics_records > 0) write_text_atomically(metrics.string(), kept.str());
  }
  const fs::path episodes = RunDir(run_dir).episodes();
  if (fs::exists(episodes)) {
    std::ifstream in(episodes);
    std::string header;
    std::getline(in, header);
    const std::size_t columns = static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1;
    std::ostringstream kept;
    kept << header << "\n";
    for (std::string line; std::getline(in, line);) {
      long long step = 0;
      if (episodes_step(line, &step, columns) && step <= env_step) {
        kept << line << "\n";
      } else {
        ++cut.episode_rows;
      }
    }
    if (cut.episode_rows > 0) write_text_atomically(episodes.string(), kept.str());
  }
  return cut;
}

}  // namespace lidarad::apps
