# Fuzzing (tests/fuzz/README.md). The harness code (harness.hpp) is one static library: the
# libFuzzer targets fuzz_<name> link it (-DSDOFID_FUZZ=ON, clang-19), and so does the normal
# test suite's fuzz_regressions_test (tests/CMakeLists.txt), which runs the committed corpus
# and reproducers through the same harnesses. sdofid-fuzz-corpus writes the seed corpora;
# sdofid-fuzz-replay runs files through a harness in any build and times them.
add_library(sdofid_fuzz_harness STATIC harness.cpp harness.hpp invariants.cpp invariants.hpp)
target_include_directories(sdofid_fuzz_harness PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_libraries(sdofid_fuzz_harness PUBLIC sdofid PRIVATE nlohmann_json::nlohmann_json)

add_executable(sdofid-fuzz-corpus make_corpus.cpp)
target_link_libraries(sdofid-fuzz-corpus PRIVATE sdofid_fuzz_harness PkgConfig::SNDFILE PkgConfig::MATIO)

# Runs files through one harness without libFuzzer and prints each one's time (replay.cpp).
add_executable(sdofid-fuzz-replay replay.cpp)
target_link_libraries(sdofid-fuzz-replay PRIVATE sdofid_fuzz_harness)

if(SDOFID_FUZZ)
  set(SDOFID_FUZZ_HARNESSES csv frf uff lvm mat api file plot sound)
  foreach(name ${SDOFID_FUZZ_HARNESSES})
    add_executable(fuzz_${name} fuzz_main.cpp)
    target_compile_definitions(fuzz_${name} PRIVATE SDOFID_FUZZ_HARNESS=${name}_one)
    target_link_libraries(fuzz_${name} PRIVATE sdofid_fuzz_harness)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  endforeach()
  list(TRANSFORM SDOFID_FUZZ_HARNESSES PREPEND fuzz_ OUTPUT_VARIABLE _targets)
  add_custom_target(fuzzers DEPENDS ${_targets} sdofid-fuzz-corpus)
endif()
