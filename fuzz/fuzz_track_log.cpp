// libFuzzer harness: track log files (<name>.tracks.json, written by the ScenarioNet importer and
// read by log replay: lidarad::load_track_log).
#include "core/track_log.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = lidarad::fuzz::write_input(data, size, ".tracks.json");
  lidarad::fuzz::expect_input_errors_only([&] {
    const lidarad::TrackLog log = lidarad::load_track_log(path);
    (void)log.sdc();
  });
  return 0;
}
