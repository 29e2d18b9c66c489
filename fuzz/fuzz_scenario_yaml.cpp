// libFuzzer harness: scenario YAML files (cosim::load_scenario_spec, with its validation).
#include "cosim/scenario.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = lidarad::fuzz::write_input(data, size, ".yaml");
  lidarad::fuzz::expect_input_errors_only([&] { (void)lidarad::cosim::load_scenario_spec(path); });
  return 0;
}
