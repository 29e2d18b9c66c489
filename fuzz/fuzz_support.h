// Shared by the libFuzzer harnesses (fuzz/*.cpp): our parsers read files, so each input is written
// to one file per process first. A harness calls the parser and accepts an InputError (the
// documented answer to a bad file); anything else escaping the parser - another exception type, a
// crash, a sanitizer report - is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace lidarad::fuzz {

/// Writes the input to <tmp>/lidarad_fuzz_<pid>/input<suffix> and returns that path (`suffix` may
/// name folders: ".ckpt/agent/ppo.pt").
inline std::string write_input(const std::uint8_t* data, std::size_t size, const std::string& suffix) {
  static const std::filesystem::path dir = [] {
    const char* shm = "/dev/shm";
    const std::filesystem::path base = std::filesystem::is_directory(shm) ? shm : std::filesystem::temp_directory_path();
    auto d = base / ("lidarad_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const std::string path = (dir / ("input" + suffix)).string();
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());  // suffix may hold folders
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs f; an InputError is the expected answer to a bad file, anything else aborts the run.
template <class F>
void expect_input_errors_only(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "finding: exception other than InputError: %s\n", e.what());
    std::abort();
  }
}

}  // namespace lidarad::fuzz
