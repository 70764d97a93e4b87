file(GLOB SDOF_ID_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(sdof-id ${SDOF_ID_SOURCES})
# The executable sits at the top of the build tree, where README and CI expect it.
set_target_properties(sdof-id PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Linked against the shared libraries Ceres names, sdof-id loads 28 of them: 8 ms of symbol
# lookups, relocations and page faults before main, more than the whole identification of a
# short record. From the static archives of the same libraries (Debian ships them in the -dev
# packages the README installs) it starts in 3-4 ms. Where an archive is missing, or for the
# sanitizer build, sdof-id is linked as the library's other users are.
option(SDOFID_STATIC_CLI "Link sdof-id against the static archives of its dependencies" ON)
set(_archives)
set(_static_ok ${SDOFID_STATIC_CLI})
if(SDOFID_SANITIZE)
  set(_static_ok OFF)
endif()
if(_static_ok)
  # Ceres 2.1 as Debian builds it: glog, gflags, SuiteSparse, CXSparse, LAPACK and ATLAS BLAS.
  foreach(name ceres glog gflags spqr cholmod amd camd ccolamd colamd suitesparseconfig cxsparse
          lapack f77blas cblas atlas blas fftw3)
    find_library(SDOFID_STATIC_${name} NAMES lib${name}.a)
    if(SDOFID_STATIC_${name})
      list(APPEND _archives ${SDOFID_STATIC_${name}})
    else()
      set(_static_ok OFF)
    endif()
  endforeach()
  foreach(name gfortran quadmath gomp)  # the compiler's own runtime archives
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${name}.a
                    OUTPUT_VARIABLE _path OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(IS_ABSOLUTE "${_path}" AND EXISTS "${_path}")
      list(APPEND _archives ${_path})
    else()
      set(_static_ok OFF)
    endif()
  endforeach()
  # Shipped only as shared libraries: METIS (for CHOLMOD), libunwind (for glog), libsndfile
  # (the sound loader) and libmatio (the MAT loader; both linked below through their pkg-config
  # targets).
  find_library(SDOFID_METIS_SO NAMES metis libmetis.so.5)
  find_library(SDOFID_UNWIND_SO NAMES unwind)
  if(NOT SDOFID_METIS_SO OR NOT SDOFID_UNWIND_SO)
    set(_static_ok OFF)
  endif()
endif()

if(_static_ok)
  message(STATUS "sdof-id: linked against the static archives of its dependencies")
  add_dependencies(sdof-id sdofid)
  target_include_directories(sdof-id PRIVATE ${PROJECT_SOURCE_DIR}/lib/include)
  target_link_libraries(sdof-id PRIVATE CLI11::CLI11 $<TARGET_FILE:sdofid>
                        -Wl,--start-group ${_archives} -Wl,--end-group
                        ${SDOFID_METIS_SO} ${SDOFID_UNWIND_SO} PkgConfig::SNDFILE PkgConfig::MATIO
                        Threads::Threads m)
  target_link_options(sdof-id PRIVATE -static-libstdc++)
else()
  message(STATUS "sdof-id: linked against shared libraries (SDOFID_STATIC_CLI off, or an archive "
                 "is missing)")
  target_link_libraries(sdof-id PRIVATE sdofid CLI11::CLI11 Threads::Threads)
endif()
