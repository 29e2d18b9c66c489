// SUMO over TraCI (libtraci): a sumo / sumo-gui server we start, or one we attach to.
#include <libsumo/libtraci.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <unordered_map>

#include "core/error.h"
#include "cosim/process_util.h"
#include "cosim/traffic_backend.h"

#define LIDARAD_SUMO_NS libtraci
#define LIDARAD_BACKEND_CLASS TraciBackend
#define LIDARAD_BACKEND_KIND BackendKind::kTraci
#define LIDARAD_IS_TRACI 1
#include "cosim/sumo_backend_impl.inc"

namespace lidarad::cosim {

std::unique_ptr<TrafficBackend> make_traci_backend() { return std::make_unique<TraciBackend>(); }

}  // namespace lidarad::cosim
