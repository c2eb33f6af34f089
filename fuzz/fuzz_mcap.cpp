// libFuzzer target for the mcap reader (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)form_fuzz::fuzz_mcap(data, size);
  return 0;
}
