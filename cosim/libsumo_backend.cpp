// In-process SUMO (libsumo). The implementation is shared with the TraCI backend.
#include <libsumo/libsumo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>
#include <unordered_map>

#include "core/error.h"
#include "cosim/process_util.h"
#include "cosim/traffic_backend.h"

#define LIDARAD_SUMO_NS libsumo
#define LIDARAD_BACKEND_CLASS LibsumoBackend
#define LIDARAD_BACKEND_KIND BackendKind::kLibsumo
#define LIDARAD_IS_TRACI 0
#include "cosim/sumo_backend_impl.inc"

namespace lidarad::cosim {

std::unique_ptr<TrafficBackend> make_libsumo_backend() { return std::make_unique<LibsumoBackend>(); }

}  // namespace lidarad::cosim
