# cmake -P check_package.cmake: installs BUILD_DIR into PREFIX and checks the package.
# Variables: BUILD_DIR PREFIX LIBDIR INCLUDEDIR VERSION SOVERSION NM READELF;
# -DSKIP_INSTALL=ON checks an existing prefix.
cmake_minimum_required(VERSION 3.25)

set(failures 0)
macro(fail message)
  message(SEND_ERROR "FAIL: ${message}")
  math(EXPR failures "${failures} + 1")
endmacro()

if(NOT SKIP_INSTALL)
  file(REMOVE_RECURSE ${PREFIX})
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${PREFIX}
                  RESULT_VARIABLE rc OUTPUT_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cmake --install failed (${rc})")
  endif()
endif()

# Files.
set(lib ${PREFIX}/${LIBDIR})
set(inc ${PREFIX}/${INCLUDEDIR})
foreach(f ${inc}/sdofid.h ${inc}/sdofid/pipeline/api.hpp ${inc}/sdofid/pipeline/identify.hpp
          ${inc}/sdofid/sdofid.hpp ${lib}/libsdofid.a ${lib}/libsdofid.so
          ${lib}/libsdofid.so.${SOVERSION} ${lib}/libsdofid.so.${VERSION}
          ${lib}/cmake/sdofid/sdofidConfig.cmake ${lib}/cmake/sdofid/sdofidConfigVersion.cmake
          ${lib}/cmake/sdofid/sdofidTargets.cmake ${lib}/pkgconfig/sdofid.pc)
  if(NOT EXISTS ${f})
    fail("not installed: ${f}")
  endif()
endforeach()

# Headers: no third-party include.
file(GLOB_RECURSE headers ${inc}/sdofid.h ${inc}/sdofid/*)
set(n_headers 0)
foreach(h ${headers})
  math(EXPR n_headers "${n_headers} + 1")
  file(STRINGS ${h} bad
       REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"](ceres|fftw|CLI|Eigen|eigen3|nlohmann|glog|gflags)")
  if(bad)
    fail("${h} includes a private dependency: ${bad}")
  endif()
endforeach()
message(STATUS "${n_headers} installed headers, none includes Ceres/FFTW/CLI11/Eigen/nlohmann")

# Exports: only sdofid::* (with its typeinfo/vtables) and the sdofid_* C functions.
set(so ${lib}/libsdofid.so.${VERSION})
execute_process(COMMAND ${NM} -D -C --defined-only ${so} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  fail("nm -D failed on ${so}")
endif()
string(REPLACE ";" "," out "${out}")  # a ';' in a name must not split the list
string(REPLACE "\n" ";" lines "${out}")
set(c_functions "")
set(n_cxx 0)
set(have_cxx_api OFF)
foreach(line IN LISTS lines)
  if(NOT line MATCHES "^[0-9a-fA-F]+ [A-Za-z] (.*)$")
    continue()
  endif()
  set(name "${CMAKE_MATCH_1}")
  if(name MATCHES "^sdofid_[a-z0-9_]+$")
    list(APPEND c_functions ${name})
  elseif(name MATCHES "^sdofid::" OR name MATCHES "^(typeinfo|typeinfo name|vtable) for sdofid::")
    math(EXPR n_cxx "${n_cxx} + 1")
    if(name MATCHES "^sdofid::detail::")
      fail("private symbol exported: ${name}")
    endif()
    if(name MATCHES "^sdofid::identify_decay_data\\(")
      set(have_cxx_api ON)
    endif()
  else()
    fail("symbol outside the API exported: ${name}")
  endif()
endforeach()
foreach(fn sdofid_identify_decay sdofid_identify_decay_with_time sdofid_identify_frf
           sdofid_identify_sweep sdofid_identify_sweep_with_time sdofid_identify_file
           sdofid_last_error sdofid_last_json sdofid_copy_last_error sdofid_copy_last_json
           sdofid_version sdofid_abi_version sdofid_default_options sdofid_method_name)
  if(NOT fn IN_LIST c_functions)
    fail("C function not exported: ${fn}")
  endif()
endforeach()
if(NOT have_cxx_api)
  fail("the C++ API (sdofid::identify_decay_data) is not exported")
endif()
list(LENGTH c_functions n_c)
message(STATUS "libsdofid.so exports ${n_c} C functions and ${n_cxx} C++ symbols, nothing else")

# SONAME.
if(READELF)
  execute_process(COMMAND ${READELF} -d ${so} OUTPUT_VARIABLE dyn)
  string(REGEX MATCH "Library soname: \\[([^]]*)\\]" _ "${dyn}")
  if(NOT CMAKE_MATCH_1 STREQUAL "libsdofid.so.${SOVERSION}")
    fail("SONAME is '${CMAKE_MATCH_1}', not libsdofid.so.${SOVERSION}")
  endif()
endif()

# pkg-config file.
file(STRINGS ${lib}/pkgconfig/sdofid.pc pc_version REGEX "^Version:")
if(NOT pc_version STREQUAL "Version: ${VERSION}")
  fail("sdofid.pc: '${pc_version}', expected 'Version: ${VERSION}'")
endif()

if(failures GREATER 0)
  message(FATAL_ERROR "${failures} package check(s) failed")
endif()
message(STATUS "package checks passed: ${PREFIX}")
