#include "model/checkpoint.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>
#include <stdexcept>


namespace lidarad::model {

void write_file_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  // flush the data to disk before the rename makes it visible
  if (FILE* f = std::fopen(tmp.c_str(), "rb")) {
    ::fsync(::fileno(f));
    std::fclose(f);
  } else {
    throw std::runtime_error("checkpoint: could not reopen temporary file " + tmp);
  }
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw std::runtime_error("checkpoint: could not rename " + tmp + " to " + path + ": " + ec.message());
  }
}

void save_archive_atomically(torch::serialize::OutputArchive& archive, const std::string& path) {
  write_file_atomically(path, [&](const std::string& tmp) { archive.save_to(tmp); });
}

void load_archive(torch::serialize::InputArchive& archive, const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("checkpoint: file not found: " + path);
  try {
    archive.load_from(path);
  } catch (const c10::Error& e) {
    throw std::runtime_error("checkpoint: cannot read " + path + " (corrupt or not a checkpoint): " +
                             e.what_without_backtrace());
  }
}

void load_module_checked(torch::nn::Module& module, torch::serialize::InputArchive& archive, const std::string& what) {
  struct Meta {
    std::vector<int64_t> shape;
    c10::ScalarType dtype;
  };
  std::vector<std::pair<std::string, Meta>> before;
  for (const auto& p : module.named_parameters(true)) before.push_back({p.key(), {p.value().sizes().vec(), p.value().scalar_type()}});
  for (const auto& b : module.named_buffers(true)) before.push_back({b.key(), {b.value().sizes().vec(), b.value().scalar_type()}});
  module.load(archive);
  std::map<std::string, torch::Tensor> after;
  for (const auto& p : module.named_parameters(true)) after[p.key()] = p.value();
  for (const auto& b : module.named_buffers(true)) after[b.key()] = b.value();
  for (const auto& [name, meta] : before) {
    const auto it = after.find(name);
    if (it == after.end() || !it->second.defined() || it->second.sizes().vec() != meta.shape ||
        it->second.scalar_type() != meta.dtype) {
      throw std::runtime_error("checkpoint: " + what + ": tensor '" + name + "' has a different shape or type than this agent's (" +
                               (it == after.end() || !it->second.defined() ? std::string("missing") : c10::str(it->second.sizes())) +
                               ", expected " + c10::str(c10::IntArrayRef(meta.shape)) + ")");
    }
  }
}

namespace {
torch::Tensor string_to_tensor(const std::string& s) {
  auto t = torch::empty({static_cast<int64_t>(s.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr(), s.data(), s.size());
  return t;
}
std::string tensor_to_string(const torch::Tensor& t) {
  auto c = t.contiguous().to(torch::kUInt8);
  return std::string(reinterpret_cast<const char*>(c.data_ptr()), static_cast<size_t>(c.numel()));
}
}  // namespace

void write_rng(torch::serialize::OutputArchive& archive, const std::string& key, const std::mt19937_64& rng) {
  std::ostringstream os;
  os << rng;
  archive.write(key, string_to_tensor(os.str()));
}

void read_rng(torch::serialize::InputArchive& archive, const std::string& key, std::mt19937_64* rng) {
  torch::Tensor t;
  archive.read(key, t);
  std::istringstream is(tensor_to_string(t));
  is >> *rng;
  if (!is) throw std::runtime_error("checkpoint: corrupt RNG state under key '" + key + "'");
}

void write_counter(torch::serialize::OutputArchive& archive, const std::string& key, int64_t value) {
  archive.write(key, torch::tensor({value}, torch::kInt64));
}

int64_t read_counter(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::Tensor t;
  archive.read(key, t);
  return t.item<int64_t>();
}

}  // namespace lidarad::model
