// sdofid-fuzz-replay HARNESS FILE...: runs files through one fuzz harness (harness.hpp) without
// libFuzzer and prints each file's wall time, to reproduce a finding in any build (Release,
// ASan + UBSan) and to find the slow inputs of a corpus (tests/fuzz/README.md, "Slow inputs").
// Exit status: 0 when every file ran, 2 on a usage error or an unreadable file; a broken
// invariant aborts as in the fuzz targets.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string_view>
#include <vector>

#include "fuzz/harness.hpp"

namespace {

const sdofid::fuzz::Harness* find_harness(std::string_view name) {
  for (const auto& h : sdofid::fuzz::harnesses())
    if (h.name == name) return &h;
  return nullptr;
}

bool replay(const sdofid::fuzz::Harness& h, const char* path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "sdofid-fuzz-replay: cannot read %s\n", path);
    return false;
  }
  const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), {}};
  const auto start = std::chrono::steady_clock::now();
  h.run(sdofid::fuzz::Bytes(bytes.data(), bytes.size()));
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - start;
  std::printf("%10.3f s  %s\n", took.count(), path);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const sdofid::fuzz::Harness* h = argc >= 3 ? find_harness(argv[1]) : nullptr;
  if (h == nullptr) {
    std::fprintf(stderr, "usage: sdofid-fuzz-replay csv|frf|uff|api|file|plot FILE...\n");
    return 2;
  }
  setenv("GLOG_minloglevel", "3", 0);  // as the fuzz targets (fuzz_main.cpp)
  bool ok = true;
  for (int i = 2; i < argc; ++i) ok = replay(*h, argv[i]) && ok;
  return ok ? 0 : 2;
}
