#include "apps/scenario_loader.h"

#include "cosim/error.h"

namespace lidarad::apps {

cosim::ScenarioSpec load_spec(const std::string& path, std::optional<double> density) {
  auto spec = cosim::load_scenario_spec(path);
  if (density) {
    if (!(*density >= 0.0 && *density <= 1.0))
      throw InputError("--density " + std::to_string(*density) + " is out of range (expected 0 to 1)");
    spec.density = *density;
  }
  return spec;
}

cosim::ScenarioProvider make_provider(const cosim::ScenarioSpec& spec) {
  return cosim::fixed_net_provider(spec);
}

}  // namespace lidarad::apps
