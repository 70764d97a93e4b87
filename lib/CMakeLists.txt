# The library's sources, by stage (docs/ARCHITECTURE.md): core types, io (loaders), dsp,
# model, estimators, fit, pipeline (classification, routes, batch), output (JSON, text, SVG),
# capi. Listed, not globbed: a new file is a decision the build file records.
# Loaders' libraries (issue 23): libsndfile for sound files (Debian libsndfile1-dev), libmatio
# for MATLAB MAT-files (Debian libmatio-dev; v7.3 through its HDF5 backend).
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET GLOBAL sndfile)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)

set(SDOFID_SOURCES
  src/capi/c_api.cpp
  src/core/error.cpp
  src/dsp/fft.cpp
  src/dsp/median.cpp
  src/dsp/peaks.cpp
  src/dsp/pulse.cpp
  src/dsp/spectrum.cpp
  src/dsp/welch.cpp
  src/estimators/backbone.cpp
  src/estimators/fdd.cpp
  src/estimators/half_power.cpp
  src/estimators/log_decrement.cpp
  src/estimators/noise_model.cpp
  src/estimators/random_decrement.cpp
  src/fit/ceres_support.cpp
  src/fit/decay_fit.cpp
  src/fit/frf_fit.cpp
  src/fit/frf_support.cpp
  src/fit/joint_decay_fit.cpp
  src/fit/joint_frf_fit.cpp
  src/fit/psd_fit.cpp
  src/fit/sweep.cpp
  src/io/csv.cpp
  src/io/csv_head.cpp
  src/io/frf.cpp
  src/io/frf_quantity.cpp
  src/io/gaps.cpp
  src/io/loaders.cpp
  src/io/lvm.cpp
  src/io/mat.cpp
  src/io/mat_read.cpp
  src/io/sound.cpp
  src/io/uff.cpp
  src/model/crlb.cpp
  src/model/oscillator.cpp
  src/model/simulate.cpp
  src/output/plot.cpp
  src/output/report.cpp
  src/pipeline/agreement.cpp
  src/pipeline/api.cpp
  src/pipeline/batch.cpp
  src/pipeline/check_options.cpp
  src/pipeline/classify.cpp
  src/pipeline/damping_model.cpp
  src/pipeline/hits.cpp
  src/pipeline/identify_ambient.cpp
  src/pipeline/identify_decay.cpp
  src/pipeline/identify_file.cpp
  src/pipeline/identify_frf.cpp
  src/pipeline/identify_frfs.cpp
  src/pipeline/identify_impact.cpp
  src/pipeline/identify_multi.cpp
  src/pipeline/identify_sweep.cpp
  src/pipeline/model_choice.cpp
  src/pipeline/modes.cpp
  src/pipeline/qualify.cpp)
list(TRANSFORM SDOFID_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
set(SDOFID_PRIVATE_HEADERS
  src/dsp/fft.hpp
  src/dsp/median.hpp
  src/fit/ceres_support.hpp
  src/fit/fit_quality.hpp
  src/fit/frf_support.hpp
  src/io/csv_head.hpp
  src/io/csv_text.hpp
  src/io/file_kind.hpp
  src/io/loaders.hpp
  src/output/format.hpp
  src/pipeline/agreement.hpp
  src/pipeline/check_options.hpp
  src/pipeline/damping_model.hpp
  src/pipeline/decay_stages.hpp
  src/pipeline/frf_route.hpp
  src/pipeline/frf_stages.hpp
  src/pipeline/modes.hpp
  src/pipeline/qualify_decay.hpp)
list(TRANSFORM SDOFID_PRIVATE_HEADERS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
# The public C++ headers (installed under include/sdofid/<stage>/); sdofid/sdofid.hpp forwards
# every one of them.
set(SDOFID_PUBLIC_HEADERS
  sdofid/sdofid.hpp
  sdofid/core/error.hpp
  sdofid/core/record.hpp
  sdofid/dsp/peaks.hpp
  sdofid/dsp/pulse.hpp
  sdofid/dsp/spectrum.hpp
  sdofid/dsp/welch.hpp
  sdofid/estimators/backbone.hpp
  sdofid/estimators/fdd.hpp
  sdofid/estimators/half_power.hpp
  sdofid/estimators/log_decrement.hpp
  sdofid/estimators/noise_model.hpp
  sdofid/estimators/random_decrement.hpp
  sdofid/fit/decay_fit.hpp
  sdofid/fit/frf_fit.hpp
  sdofid/fit/joint_decay_fit.hpp
  sdofid/fit/joint_frf_fit.hpp
  sdofid/fit/psd_fit.hpp
  sdofid/fit/sweep.hpp
  sdofid/io/csv.hpp
  sdofid/io/frf.hpp
  sdofid/io/frf_quantity.hpp
  sdofid/io/gaps.hpp
  sdofid/io/lvm.hpp
  sdofid/io/mat.hpp
  sdofid/io/sound.hpp
  sdofid/io/uff.hpp
  sdofid/model/crlb.hpp
  sdofid/model/oscillator.hpp
  sdofid/model/simulate.hpp
  sdofid/output/plot.hpp
  sdofid/output/report.hpp
  sdofid/pipeline/ambient.hpp
  sdofid/pipeline/api.hpp
  sdofid/pipeline/batch.hpp
  sdofid/pipeline/classify.hpp
  sdofid/pipeline/hits.hpp
  sdofid/pipeline/identify.hpp
  sdofid/pipeline/identify_multi.hpp
  sdofid/pipeline/qualify.hpp)
set(SDOFID_HEADERS ${SDOFID_PUBLIC_HEADERS})
list(TRANSFORM SDOFID_HEADERS PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/include/)
set(SDOFID_C_HEADER ${CMAKE_CURRENT_SOURCE_DIR}/include/sdofid.h)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# 0.x releases may break the ABI with every minor version: SONAME libsdofid.so.0.1 then,
# libsdofid.so.N from 1.0 on. VERSION is the full project version.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(SDOFID_SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
else()
  set(SDOFID_SOVERSION ${PROJECT_VERSION_MAJOR})
endif()
set(SDOFID_SOVERSION ${SDOFID_SOVERSION} PARENT_SCOPE)  # for cmake/sdofidPackageTests.cmake

# Visibility: every object is compiled with -fvisibility=hidden, and each source first reads
# a generated header that declares the public headers' names under `#pragma GCC visibility
# push(default)`. So exactly the public API (sdofid/*.hpp, sdofid.h) has default visibility,
# without export macros in every header; cmake/sdofid.map then exports only sdofid::* and
# sdofid_* from the shared library.
set(SDOFID_VISIBILITY_HEADER ${CMAKE_CURRENT_BINARY_DIR}/sdofid_public_visibility.hpp)
set(_content "// Generated by lib/CMakeLists.txt: the public API has default visibility.\n")
string(APPEND _content "#pragma GCC visibility push(default)\n")
foreach(h ${SDOFID_HEADERS})
  string(APPEND _content "#include \"${h}\"\n")
endforeach()
string(APPEND _content "#pragma GCC visibility pop\n")
file(CONFIGURE OUTPUT ${SDOFID_VISIBILITY_HEADER} CONTENT "${_content}")

# One set of objects (position independent) for the static and the shared library.
add_library(sdofid_objects OBJECT ${SDOFID_SOURCES} ${SDOFID_PRIVATE_HEADERS} ${SDOFID_HEADERS}
            ${SDOFID_C_HEADER})
target_include_directories(sdofid_objects
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Ceres, FFTW, Eigen and nlohmann_json are private: the public headers use none of them.
target_link_libraries(sdofid_objects PRIVATE Ceres::ceres Eigen3::Eigen PkgConfig::FFTW3
                      PkgConfig::SNDFILE PkgConfig::MATIO nlohmann_json::nlohmann_json Threads::Threads)
target_compile_features(sdofid_objects PUBLIC cxx_std_23)
target_compile_definitions(sdofid_objects PRIVATE SDOFID_BUILDING
                           SDOFID_VERSION_STRING="${PROJECT_VERSION}")
target_compile_options(sdofid_objects PRIVATE "SHELL:-include ${SDOFID_VISIBILITY_HEADER}")
set_target_properties(sdofid_objects PROPERTIES POSITION_INDEPENDENT_CODE ON
                      CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)

# The static library: the target `sdofid` the tests, tools and benchmarks link.
add_library(sdofid STATIC $<TARGET_OBJECTS:sdofid_objects>)
add_library(sdofid::sdofid ALIAS sdofid)
# The shared library libsdofid.so (installed as sdofid::sdofid).
add_library(sdofid_shared SHARED $<TARGET_OBJECTS:sdofid_objects>)
add_library(sdofid::sdofid_shared ALIAS sdofid_shared)

foreach(lib sdofid sdofid_shared)
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${lib} PUBLIC cxx_std_23)
  target_link_libraries(${lib} PRIVATE Ceres::ceres PkgConfig::FFTW3 PkgConfig::SNDFILE PkgConfig::MATIO
                        Threads::Threads)
  set_target_properties(${lib} PROPERTIES OUTPUT_NAME sdofid)
endforeach()
set_target_properties(sdofid PROPERTIES EXPORT_NAME sdofid_static POSITION_INDEPENDENT_CODE ON)
set(SDOFID_VERSION_SCRIPT ${PROJECT_SOURCE_DIR}/cmake/sdofid.map)
set_target_properties(sdofid_shared PROPERTIES EXPORT_NAME sdofid
                      VERSION ${PROJECT_VERSION} SOVERSION ${SDOFID_SOVERSION}
                      LINK_DEPENDS ${SDOFID_VERSION_SCRIPT})
target_link_options(sdofid_shared PRIVATE "LINKER:--version-script=${SDOFID_VERSION_SCRIPT}")
if(NOT SDOFID_SANITIZE)
  target_link_options(sdofid_shared PRIVATE "LINKER:--no-undefined")  # self-contained
endif()

# sdofid.h is plain C: compile it as strict C99.
add_library(sdofid_c_header_check OBJECT ${PROJECT_SOURCE_DIR}/cmake/c_header_check.c)
target_include_directories(sdofid_c_header_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_target_properties(sdofid_c_header_check PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                      C_EXTENSIONS OFF)
target_compile_options(sdofid_c_header_check PRIVATE -pedantic-errors -Werror)

# --- Installation: headers, both libraries, CMake package config, pkg-config file.
install(TARGETS sdofid_shared sdofid EXPORT sdofidTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(h ${SDOFID_PUBLIC_HEADERS})
  get_filename_component(_dir ${h} DIRECTORY)
  install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/include/${h} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${_dir})
endforeach()
install(FILES ${SDOFID_C_HEADER} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

set(SDOFID_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sdofid)
install(EXPORT sdofidTargets NAMESPACE sdofid:: DESTINATION ${SDOFID_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sdofidConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/sdofidConfig.cmake
                              INSTALL_DESTINATION ${SDOFID_CMAKE_DIR})
# 0.x: only the same minor version is compatible (as the SONAME says).
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(_compat SameMinorVersion)
else()
  set(_compat SameMajorVersion)
endif()
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sdofidConfigVersion.cmake
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY ${_compat})
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sdofidConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sdofidConfigVersion.cmake
        DESTINATION ${SDOFID_CMAKE_DIR})

# pkg-config: prefix relative to the .pc file's directory (relocatable).
set(_pcdir ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
file(RELATIVE_PATH SDOFID_PC_RELATIVE_PREFIX /prefix/${_pcdir} /prefix)
string(REGEX REPLACE "/$" "" SDOFID_PC_RELATIVE_PREFIX "${SDOFID_PC_RELATIVE_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/sdofid.pc.in ${CMAKE_CURRENT_BINARY_DIR}/sdofid.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sdofid.pc DESTINATION ${_pcdir})
