// libFuzzer target for the velodyne_pcap reader (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)form_fuzz::fuzz_velodyne_pcap(data, size);
  return 0;
}
