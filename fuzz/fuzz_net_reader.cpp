// libFuzzer harness: SUMO net files as the importers read them (networks::detail::parse_net, the
// reader of the nets netconvert writes, used for routes and counts). Its documented answer to an
// unreadable net is a BackendError (netconvert wrote it), accepted here as well.
#include "fuzz/fuzz_support.h"
#include "networks/import_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = lidarad::fuzz::write_input(data, size, ".net.xml");
  lidarad::fuzz::expect_input_errors_only([&] {
    try {
      (void)lidarad::networks::detail::parse_net(path);
    } catch (const lidarad::BackendError&) {
    }
  });
  return 0;
}
