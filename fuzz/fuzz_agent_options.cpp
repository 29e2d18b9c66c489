// libFuzzer harness: agent option YAML (`lidarad train --config FILE`): apps::load_agent_config,
// then every agent's option parser and validation (apps::resolved_agent_config, which also writes
// the resolved options back as YAML). The first input byte picks the agent, the rest is the file.
#include <string>
#include <vector>

#include "apps/agent_factory.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  static const std::vector<std::string> names = lidarad::apps::agent_names();
  const std::string& name = names[data[0] % names.size()];
  const std::string path = lidarad::fuzz::write_input(data + 1, size - 1, ".yaml");
  lidarad::fuzz::expect_input_errors_only([&] {
    const YAML::Node config = lidarad::apps::load_agent_config(path);
    (void)lidarad::apps::resolved_agent_config(name, config, 0, "cpu");
  });
  return 0;
}
