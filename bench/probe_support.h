// What the probe programs (bench_model_*_probe) share: a trained agent loaded from a run folder
// with the scenario it ran on, and main()'s parse / run / report-input-errors frame.
#pragma once

#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <yaml-cpp/yaml.h>

#include "apps/agent_factory.h"
#include "apps/agent_policy.h"
#include "apps/run_dir.h"
#include "apps/scenario_loader.h"
#include "model/process_settings.h"

namespace lidarad::bench {

/// A trained agent and the scenario of its run.
struct ProbedRun {
  apps::CheckpointRef ref;               ///< the run folder and the checkpoint folder read
  YAML::Node config;                     ///< the run's config.yaml
  std::string agent_name;                ///< config train.agent
  cosim::ScenarioSpec spec;              ///< `scenario` or the run's own, at the run's density
  std::unique_ptr<model::Agent> agent;   ///< built from config agent:, the checkpoint loaded, on the CPU
};

/// Loads the latest checkpoint of `run_dir` (or the checkpoints/step_N folder it names) and the
/// scenario `scenario` (empty: the run's own). Throws for a missing or broken run.
inline ProbedRun load_probed_run(const std::string& run_dir, const std::string& scenario) {
  apps::CheckpointRef ref = apps::resolve_checkpoint(run_dir);
  YAML::Node config = YAML::LoadFile(ref.run.config());
  auto name = config["train"]["agent"].as<std::string>();
  std::optional<double> density;
  if (config["scenario"]["density"]) density = config["scenario"]["density"].as<double>();
  auto spec = apps::load_spec(scenario.empty() ? config["train"]["scenario"].as<std::string>() : scenario, density);
  auto agent = apps::make_agent(name, ObservationSpec::metadrive(), config["agent"],
                                config["train"]["seed"].as<uint64_t>(), "cpu");
  apps::load_agent_checkpoint(agent.get(), ref.checkpoint);
  return ProbedRun{std::move(ref), config, std::move(name), std::move(spec), std::move(agent)};
}

/// Parses the command line of `app`, applies the process-wide settings and returns run()'s exit
/// code; an exception (a bad run folder, scenario or config: an input error, not a crash) is
/// printed as "NAME: what" and exits 2.
template <class Run>
int probe_main(CLI::App& app, int argc, char** argv, const char* name, Run run) {
  CLI11_PARSE(app, argc, argv);
  model::apply_process_settings(model::ProcessSettings{});
  try {
    return run();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", name, e.what());
    return 2;
  }
}

}  // namespace lidarad::bench
