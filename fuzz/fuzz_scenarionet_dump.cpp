// libFuzzer harness: the ScenarioNet reader's output as the importer's C++ side consumes it (the
// JSON dump of networks/scenarionet_reader.py): networks::detail::check_reader_dump, then the SDC
// distance and the plain-XML net (no netconvert run). A dump the importer cannot use is the
// reader's fault (BackendError, as run_reader reports unreadable JSON); no drivable lane is an
// InputError; both are accepted, anything else is a finding.
#include <string>
#include <vector>

#include "fuzz/fuzz_support.h"
#include "networks/import_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace d = lidarad::networks::detail;
  const auto dump = nlohmann::json::parse(data, data + size, nullptr, false);
  if (dump.is_discarded()) return 0;  // not JSON: run_reader's BackendError, nothing of ours runs
  lidarad::fuzz::expect_input_errors_only([&] {
    try {
      d::check_reader_dump(dump, "fuzz.pkl");
      (void)d::sdc_moving_distance(dump);
      std::vector<std::string> notes;
      (void)d::scenarionet_plain_net(dump, lidarad::networks::ImportOptions{}, "fuzz.pkl", &notes);
    } catch (const lidarad::BackendError&) {
    }
  });
  return 0;
}
