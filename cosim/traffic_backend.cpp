#include "cosim/traffic_backend.h"

#include "core/error.h"
#include "cosim/process_util.h"

namespace lidarad::cosim {

std::unique_ptr<TrafficBackend> make_libsumo_backend();
std::unique_ptr<TrafficBackend> make_traci_backend();

BackendKind parse_backend_kind(const std::string& name) {
  if (name == "libsumo") return BackendKind::kLibsumo;
  if (name == "traci") return BackendKind::kTraci;
  throw InputError("unknown backend '" + name + "': expected 'libsumo' or 'traci'");
}

std::string to_string(BackendKind kind) { return kind == BackendKind::kLibsumo ? "libsumo" : "traci"; }

std::unique_ptr<TrafficBackend> make_traffic_backend(BackendKind kind) {
  return kind == BackendKind::kLibsumo ? make_libsumo_backend() : make_traci_backend();
}

std::vector<std::string> sumo_arguments(const SumoStartOptions& o) {
  std::vector<std::string> args = {
      "--net-file", o.net_file,
      "--step-length", format_number(o.step_length),
      "--seed", std::to_string(o.seed),
      "--collision.action", "warn",
      "--collision.check-junctions", "true",
      "--collision.mingap-factor", "0",
      "--time-to-teleport", "-1",
      "--carfollow.model", "IDM",
      "--lanechange.duration", format_number(o.lane_change_duration),
      "--default.speeddev", "0",
      "--no-step-log", "true",
      "--no-warnings", "true",
      "--xml-validation", "never",
      "--begin", "0",
  };
  for (const auto& a : o.extra_args) args.push_back(a);
  return args;
}

}  // namespace lidarad::cosim
