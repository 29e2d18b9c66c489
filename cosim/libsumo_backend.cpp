// In-process SUMO (libsumo): SumoBackend over libsumo's classes.
#include <libsumo/libsumo.h>

#include "cosim/sumo_backend.h"

namespace lidarad::cosim {
namespace {

struct LibsumoApi {
  using Simulation = libsumo::Simulation;
  using Vehicle = libsumo::Vehicle;
  using VehicleType = libsumo::VehicleType;
  using Route = libsumo::Route;
  using Edge = libsumo::Edge;
  using Lane = libsumo::Lane;
  using GUI = libsumo::GUI;
  static constexpr BackendKind kKind = BackendKind::kLibsumo;
};

}  // namespace

std::unique_ptr<TrafficBackend> make_libsumo_backend() { return std::make_unique<SumoBackend<LibsumoApi>>(); }

}  // namespace lidarad::cosim
