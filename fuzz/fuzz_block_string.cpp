// libFuzzer harness: block strings (map.blocks in a scenario YAML, e.g. "SCrX"): the first byte
// picks the seed, the rest is the string given to networks::generate_map.
#include "fuzz/fuzz_support.h"
#include "networks/block_generator.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string blocks(reinterpret_cast<const char*>(data) + 1, size - 1);
  lidarad::fuzz::expect_input_errors_only([&] { (void)lidarad::networks::generate_map(blocks, data[0]); });
  return 0;
}
