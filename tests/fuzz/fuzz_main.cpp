// The libFuzzer entry point of one harness (harness.hpp), chosen at compile time by
// SDOFID_FUZZ_HARNESS (tests/fuzz/CMakeLists.txt builds one executable per harness).
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "fuzz/harness.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Ceres logs through glog: a screen of "Error in evaluating the ResidualBlock" per failed
  // solve would dominate the run's time. GLOG_minloglevel in the environment wins.
  setenv("GLOG_minloglevel", "3", 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sdofid::fuzz::SDOFID_FUZZ_HARNESS(sdofid::fuzz::Bytes(data, size));
  return 0;
}
