include(GoogleTest)
# Paths the tests read: the project's sample records and the shared case set beside the project.
set(SDOFID_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared CACHE PATH "The shared read-only material")
set(SDOFID_TEST_DEFINES
  SDOFID_SHARED_DIR="${SDOFID_SHARED_DIR}"
  SDOFID_SAMPLES_DIR="${PROJECT_SOURCE_DIR}/sample_records"
  SDOFID_CLI="$<TARGET_FILE:sdof-id>")

# One executable per *_test.cpp; the folders mirror lib/src (io/, dsp/, ..., cli/ for the CLI).
file(GLOB_RECURSE SDOFID_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(test_source ${SDOFID_TESTS})
  get_filename_component(test_name ${test_source} NAME_WE)
  add_executable(${test_name} ${test_source})
  target_link_libraries(${test_name} PRIVATE sdofid GTest::gtest_main nlohmann_json::nlohmann_json Threads::Threads)
  target_include_directories(${test_name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${test_name} PRIVATE ${SDOFID_TEST_DEFINES})
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600)
endforeach()
# The MAT loader's tests write their files with libmatio itself (tests/io/mat_writer.hpp).
target_link_libraries(mat_test PRIVATE PkgConfig::MATIO)

# The shared scorer over every case: f_n and zeta within tolerance, bad input refused.
find_program(SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SYSTEM_PYTHON3 AND EXISTS ${SDOFID_SHARED_DIR}/score.py)
  add_test(NAME shared_cases_score
           COMMAND ${SYSTEM_PYTHON3} ${SDOFID_SHARED_DIR}/score.py $<TARGET_FILE:sdof-id> ${SDOFID_SHARED_DIR}/cases)
  set_tests_properties(shared_cases_score PROPERTIES TIMEOUT 900)
endif()

# Golden outputs: the CLI's JSON, text report, SVG plots, summary and HTML report on every sample
# record, shared case, real record and field case, byte for byte (tests/golden/golden.py).
if(SYSTEM_PYTHON3)
  add_test(NAME golden_outputs
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/golden/golden.py $<TARGET_FILE:sdof-id> check)
  set_tests_properties(golden_outputs PROPERTIES TIMEOUT 900)
endif()

# Quiet: nothing on stderr but sdof-id's own lines (no Ceres/glog output) on every golden record.
if(SYSTEM_PYTHON3)
  add_test(NAME cli_quiet_stderr
           COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/quiet_stderr.py $<TARGET_FILE:sdof-id>)
  set_tests_properties(cli_quiet_stderr PROPERTIES TIMEOUT 900)
endif()

# Function size limits for lib/ and tools/ (pmccabe; the limits and why: tests/complexity/check.py).
find_program(PMCCABE pmccabe)
if(SYSTEM_PYTHON3 AND PMCCABE)
  add_test(NAME complexity_limits COMMAND ${SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/complexity/check.py)
elseif(SYSTEM_PYTHON3)
  add_test(NAME complexity_limits COMMAND ${CMAKE_COMMAND} -E echo "pmccabe not found: install it (README set-up command)")
  set_tests_properties(complexity_limits PROPERTIES WILL_FAIL ON)
endif()

# The fuzz harnesses over the committed corpus and every reproducer (tests/fuzz/README.md).
if(TARGET fuzz_regressions_test)
  target_link_libraries(fuzz_regressions_test PRIVATE sdofid_fuzz_harness)
  target_compile_definitions(fuzz_regressions_test PRIVATE
                             SDOFID_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
endif()
