# Benchmarks. Built by default (SDOFID_BUILD_BENCH=ON) but never run as timed tests: CTest runs
# only a seconds-long smoke version of each (label "bench"). The full runs: bench/run_all.sh.

# Google Benchmark micro-benchmarks: one executable per bench/<name>_bench.cpp.
find_package(benchmark REQUIRED)
file(GLOB SDOFID_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(bench_source ${SDOFID_BENCHES})
  get_filename_component(bench_name ${bench_source} NAME_WE)
  add_executable(${bench_name} ${bench_source})
  target_link_libraries(${bench_name} PRIVATE sdofid benchmark::benchmark)
endforeach()

# Accuracy against the Cramer-Rao bound (Monte Carlo; writes tables and SVG plots).
add_executable(bench_accuracy accuracy.cpp)
target_link_libraries(bench_accuracy PRIVATE sdofid Threads::Threads)

# Coverage of the reported 95 % intervals under AR(1) and multiplicative noise (issue 22 item 2).
add_executable(bench_coverage coverage.cpp)
target_link_libraries(bench_coverage PRIVATE sdofid)

# False-alarm rate of every suspicion, warning and refusal on clean records (issue 22 item 6).
add_executable(bench_false_alarms false_alarms.cpp)
target_link_libraries(bench_false_alarms PRIVATE sdofid)
target_include_directories(bench_false_alarms PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # impact_sim.hpp

# The impact route and the joint fit of several responses against the CRLB, and the FRF shape
# chosen by BIC (issue 21, "How it is checked").
add_executable(bench_routes routes.cpp)
target_link_libraries(bench_routes PRIVATE sdofid Threads::Threads)

# The global fit of several FRFs of one pole against the summed-information CRLB (issue 21,
# item 5).
add_executable(bench_joint_frf joint_frf.cpp)
target_link_libraries(bench_joint_frf PRIVATE sdofid)

# Speed and memory of `sdof-id FILE --json` against pandas.read_csv, and the library's stages.
add_executable(bench_speed speed.cpp)
target_link_libraries(bench_speed PRIVATE sdofid nlohmann_json::nlohmann_json)
add_dependencies(bench_speed sdof-id)

if(SDOFID_BUILD_TESTS)
  set(smoke_dir ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  file(MAKE_DIRECTORY ${smoke_dir})
  # 10 realisations on a thinned grid; --check fails on a missing bound or a recommended estimate
  # that fails or is off by more than 3 bounds (RMSE) at 20 dB.
  add_test(NAME bench_accuracy_smoke
           COMMAND bench_accuracy --quick --check --markdown ${smoke_dir}/accuracy.md
                   --csv ${smoke_dir}/accuracy.csv --svg-dir ${smoke_dir})
  # 10^4 and 10^5 samples, one run each; --check fails on a failed run or a wrong answer.
  add_test(NAME bench_speed_smoke
           COMMAND bench_speed --sdof-id $<TARGET_FILE:sdof-id> --quick --check --tmpdir ${smoke_dir}
                   --markdown ${smoke_dir}/speed.md --svg-dir ${smoke_dir})
  # 5 records per configuration: the bench runs (its numbers: bench/RESULTS.md, 200 per row).
  add_test(NAME bench_coverage_smoke COMMAND bench_coverage --reps 5)
  # 1 record per grid point (81 records): the bench runs (its numbers: bench/RESULTS.md).
  add_test(NAME bench_false_alarms_smoke COMMAND bench_false_alarms --reps 1)
  add_test(NAME bench_routes_smoke COMMAND bench_routes --reps 1 --threads 1)
  add_test(NAME bench_joint_frf_smoke COMMAND bench_joint_frf --reps 3)
  set_tests_properties(bench_accuracy_smoke bench_speed_smoke bench_coverage_smoke
                       bench_false_alarms_smoke bench_routes_smoke bench_joint_frf_smoke
                       PROPERTIES LABELS bench TIMEOUT 300)
  if(TARGET csv_bench)
    add_test(NAME csv_bench_smoke COMMAND csv_bench --benchmark_min_time=0.01)
    set_tests_properties(csv_bench_smoke PROPERTIES LABELS bench TIMEOUT 300)
  endif()
endif()
