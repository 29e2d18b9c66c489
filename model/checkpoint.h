// Atomic checkpoint files: everything an agent saves goes through these helpers.
#pragma once

#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include <torch/torch.h>

namespace lidarad::model {

/// Writes a file atomically: `write` fills `<path>.tmp.<pid>`, which is flushed and renamed over
/// `path`, so a crash leaves either the old or the new file, never a half-written one.
/// Throws std::runtime_error naming the path when writing or renaming fails.
void write_file_atomically(const std::string& path, const std::function<void(const std::string& tmp_path)>& write);

/// Saves a torch archive atomically to `path`.
void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path);

/// Loads a torch archive from `path`; throws std::runtime_error naming the path when it is missing
/// or unreadable.
void load_archive(torch::serialize::InputArchive& archive, const std::string& path);

/// module.load(archive), refusing (std::runtime_error naming `what` and the tensor) an archive
/// whose parameters or buffers differ in shape or dtype from the module's own: LibTorch's load
/// replaces each tensor with whatever the archive holds, so a foreign or crafted checkpoint would
/// otherwise give a module of the wrong shape that fails (or computes nonsense) later.
void load_module_checked(torch::nn::Module& module, torch::serialize::InputArchive& archive, const std::string& what);

/// Stores a std::mt19937_64 state in `archive` under `key` (as its textual state).
void write_rng(torch::serialize::OutputArchive& archive, const std::string& key, const std::mt19937_64& rng);

/// Restores a std::mt19937_64 stored by write_rng.
void read_rng(torch::serialize::InputArchive& archive, const std::string& key, std::mt19937_64* rng);

/// Stores / restores a signed 64-bit counter under `key`.
void write_counter(torch::serialize::OutputArchive& archive, const std::string& key, int64_t value);
int64_t read_counter(torch::serialize::InputArchive& archive, const std::string& key);

}  // namespace lidarad::model
