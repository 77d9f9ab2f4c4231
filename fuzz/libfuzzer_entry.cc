// libFuzzer's entry point for one target, chosen at compile time (fuzz/CMakeLists.txt builds
// one executable per target from this file).
#include "fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return uwsfm::fuzz::UWSFM_FUZZ_TARGET(data, size);
}
