// libFuzzer target for the kitti_bin reader (see fuzz_targets.hpp).
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)form_fuzz::fuzz_kitti_bin(data, size);
  return 0;
}
