// libFuzzer harness: SUMO net files as the env reads them (cosim::RoadMap::load: lanes, shapes,
// junctions, connections).
#include "cosim/road_map.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = lidarad::fuzz::write_input(data, size, ".net.xml");
  lidarad::fuzz::expect_input_errors_only([&] { (void)lidarad::cosim::RoadMap::load(path); });
  return 0;
}
