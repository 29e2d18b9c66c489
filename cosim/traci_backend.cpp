// SUMO over TraCI (libtraci): SumoBackend over libtraci's classes, for a sumo / sumo-gui server we
// start or one we attach to.
#include <libsumo/libtraci.h>

#include "cosim/sumo_backend.h"

namespace lidarad::cosim {
namespace {

struct TraciApi {
  using Simulation = libtraci::Simulation;
  using Vehicle = libtraci::Vehicle;
  using VehicleType = libtraci::VehicleType;
  using Route = libtraci::Route;
  using Edge = libtraci::Edge;
  using Lane = libtraci::Lane;
  using GUI = libtraci::GUI;
  static constexpr BackendKind kKind = BackendKind::kTraci;
};

}  // namespace

std::unique_ptr<TrafficBackend> make_traci_backend() { return std::make_unique<SumoBackend<TraciApi>>(); }

}  // namespace lidarad::cosim
