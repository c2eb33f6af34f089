// libFuzzer target for the ouster_pcap reader (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)form_fuzz::fuzz_ouster_pcap(data, size);
  return 0;
}
