// libFuzzer entry point; DGKIT_FUZZ_ENTRY names the function of fuzz_targets*.hpp to call
// (set per executable by fuzz/CMakeLists.txt).
#include "fuzz_targets_more.hpp"
#include "fuzz_targets_train.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  dgkit::fuzz::DGKIT_FUZZ_ENTRY(data, size);
  return 0;
}
