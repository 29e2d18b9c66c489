// Runs a shell command or the built lidarad program from a test and collects what it printed.
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace lidarad::testing {

/// What a command did: its exit status (-1 when it did not exit normally) and its output.
struct ProgramRun {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr together
};

/// `s` in single quotes, for a shell command line (s must not contain a single quote).
inline std::string quoted(const std::string& s) { return "'" + s + "'"; }

/// Runs `cmd` with /bin/sh, stderr joined to stdout.
inline ProgramRun run_shell(const std::string& cmd) {
  ProgramRun r;
  FILE* pipe = ::popen((cmd + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.output.append(buf.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

#ifdef LIDARAD_BIN
/// Runs the built lidarad program (LIDARAD_BIN, set by tests/CMakeLists.txt) with `args`
/// (quoted where needed).
inline ProgramRun lidarad(const std::string& args) { return run_shell(quoted(LIDARAD_BIN) + " " + args); }
#endif

}  // namespace lidarad::testing
