cmake_minimum_required(VERSION 3.25)
project(sdofid VERSION 0.1.0 DESCRIPTION "Identification of single-degree-of-freedom oscillators"
        LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SDOFID_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SDOFID_BUILD_BENCH "Build the benchmarks under bench/" ON)
option(SDOFID_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer harnesses (tests/fuzz/README.md): clang only (Debian's clang-19; clang 14 cannot
# compile GCC 12's <expected>), in a build directory of their own. Everything is instrumented
# for coverage (fuzzer-no-link) and built with ASan + UBSan; only the harnesses link libFuzzer.
option(SDOFID_FUZZ "Build the libFuzzer harnesses under tests/fuzz (clang, ASan + UBSan)" OFF)

add_compile_options(-Wall -Wextra)
# GCC 12 reports a false -Wrestrict inside libstdc++ for std::string concatenation (GCC PR 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()
# Eigen takes glibc's malloc as 16-byte aligned except under AddressSanitizer
# (Eigen/src/Core/util/Memory.h tests __SANITIZE_ADDRESS__), where it over-allocates and
# offsets the pointer (handmade_aligned_malloc). Debian's Ceres is built without the sanitizer,
# and the linker keeps one copy of each inline Eigen template: memory allocated by our copy of
# JacobiSVD was freed by Ceres' BDCSVD with plain free ("attempting free on address which was
# not malloc()-ed" in ceres::Covariance DENSE_SVD once a problem has more than 16 parameters,
# where BDCSVD divides). ASan's allocator returns 16-byte aligned blocks on x86-64, so the
# sanitized builds use the scheme Ceres was built with.
set(SDOFID_EIGEN_MALLOC_AS_CERES EIGEN_MALLOC_ALREADY_ALIGNED=1)
if(SDOFID_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(${SDOFID_EIGEN_MALLOC_AS_CERES})
endif()
if(SDOFID_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SDOFID_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-19 "
                        "-DCMAKE_C_COMPILER=clang-19)")
  endif()
  # -O1 and line tables only (as OSS-Fuzz builds): the Ceres templates compile in a fraction of
  # the time of -O2 -g, and reports still name file and line. Assertions stay on (no NDEBUG).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined -O1 -gline-tables-only -UNDEBUG)
  add_link_options(-fsanitize=address,undefined)
  add_compile_definitions(${SDOFID_EIGEN_MALLOC_AS_CERES})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

add_subdirectory(lib)
add_subdirectory(tools)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sample_records/CMakeLists.txt)
  add_subdirectory(sample_records)
endif()

if(SDOFID_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SDOFID_FUZZ OR SDOFID_BUILD_TESTS)
  add_subdirectory(tests/fuzz)  # the harnesses: libFuzzer targets, or the regression test's
endif()
if(SDOFID_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# --- libsdofid as a package for other software (cmake/, python/, examples/).
if(SDOFID_BUILD_TESTS)
  include(cmake/sdofidPackageTests.cmake)
endif()
option(SDOFID_BUILD_PYTHON "Build the Python module sdofid (pybind11) under python/" OFF)
if(SDOFID_BUILD_PYTHON)
  add_subdirectory(python)
endif()
