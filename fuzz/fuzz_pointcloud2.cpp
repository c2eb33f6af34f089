// libFuzzer target for the pointcloud2 reader (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)form_fuzz::fuzz_pointcloud2(data, size);
  return 0;
}
