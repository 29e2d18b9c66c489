// Small POSIX helpers for starting and watching a SUMO server process.
#pragma once

#include <atomic>
#include <string>
#include <vector>

namespace lidarad::cosim {

/// Full path of `name` (searched on PATH unless it contains '/'), or "" when not executable.
std::string find_executable(const std::string& name);
/// True when a TCP socket can bind 127.0.0.1:`port` right now.
bool port_is_free(int port);
/// A loopback TCP port that is free right now (the OS picks it).
int find_free_port();
/// A path in the temporary folder, unique to this process: <tmp>/<pid>-<n>-<stem>.
std::string make_temp_path(const std::string& stem);
/// Starts `args[0]` with `args`, stdout and stderr to `log_path`; returns the pid. Throws
/// BackendError when it cannot be started.
int spawn_process(const std::vector<std::string>& args, const std::string& log_path);
/// True while process `pid` (a child of ours) has not exited.
bool process_alive(int pid);
/// Terminates and reaps process `pid` (SIGTERM, then SIGKILL after 2 s).
void stop_process(int pid);
/// The last `max_chars` characters of a text file ("" when it cannot be read).
std::string read_tail(const std::string& path, size_t max_chars);
/// A double printed with enough digits to round-trip, for SUMO's string arguments.
std::string format_number(double value);
/// Number of live libsumo backends in this process.
std::atomic<int>& libsumo_instances();

}  // namespace lidarad::cosim
