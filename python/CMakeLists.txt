# The Python package `sdofid`, built with -DSDOFID_BUILD_PYTHON=ON into build/python/sdofid/:
# the compiled extension sdofid._sdofid (pybind11) beside the package's Python files (copied
# from python/sdofid/ at build time); use it with PYTHONPATH=build/python. The extension links
# the static library (position-independent), so it needs no libsdofid.so at run time.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)  # Debian's python3 with python3-numpy
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no LTO (slow on 2 cores, and the library itself is not LTO-built).
pybind11_add_module(sdofid_python MODULE NO_EXTRAS sdofid_module.cpp)
target_link_libraries(sdofid_python PRIVATE sdofid)
set(_package_dir ${CMAKE_CURRENT_BINARY_DIR}/sdofid)
set_target_properties(sdofid_python PROPERTIES OUTPUT_NAME _sdofid CXX_VISIBILITY_PRESET hidden
                      LIBRARY_OUTPUT_DIRECTORY ${_package_dir})

# The package's Python files, copied beside the extension whenever one changes.
set(SDOFID_PYTHON_SOURCES __init__.py _api.py _batch.py _errors.py _frame.py dask.py)
set(_copies)
set(_sources)
foreach(_f IN LISTS SDOFID_PYTHON_SOURCES)
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/sdofid/${_f})
  add_custom_command(OUTPUT ${_package_dir}/${_f}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_src} ${_package_dir}/${_f}
                     DEPENDS ${_src} COMMENT "Python package file sdofid/${_f}" VERBATIM)
  list(APPEND _copies ${_package_dir}/${_f})
  list(APPEND _sources ${_src})
endforeach()
add_custom_target(sdofid_python_files ALL DEPENDS ${_copies})
add_dependencies(sdofid_python sdofid_python_files)
# The module of earlier builds (build/python/sdofid.cpython-*.so) would shadow nothing (a
# package wins over a module of the same name) but misleads: remove it.
file(GLOB _stale_module ${CMAKE_CURRENT_BINARY_DIR}/sdofid.cpython-*.so)
if(_stale_module)
  file(REMOVE ${_stale_module})
endif()

include(GNUInstallDirs)
set(SDOFID_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages
    CACHE PATH "Where `cmake --install` puts the Python module (relative to the prefix)")
install(TARGETS sdofid_python LIBRARY DESTINATION ${SDOFID_PYTHON_INSTALL_DIR}/sdofid)
install(FILES ${_sources} DESTINATION ${SDOFID_PYTHON_INSTALL_DIR}/sdofid)

if(SDOFID_BUILD_TESTS)
  set(_env PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}:${CMAKE_CURRENT_SOURCE_DIR}/tests
           SDOFID_SHARED_DIR=${SDOFID_SHARED_DIR}
           SDOFID_SAMPLES_DIR=${PROJECT_SOURCE_DIR}/sample_records
           SDOFID_CLI=$<TARGET_FILE:sdof-id>
           SDOFID_SHARED_LIB=$<TARGET_FILE:sdofid_shared>)
  add_test(NAME python_module_tests
           COMMAND ${Python_EXECUTABLE} -m unittest discover -v -s ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  add_test(NAME python_example
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/example.py
                   ${PROJECT_SOURCE_DIR}/sample_records/decay_light.csv)
  # Same numbers from the CLI batch, identify_many and Dask (2 worker processes) on 200
  # records (python/tests/same_numbers.py).
  add_test(NAME python_same_numbers
           COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tests/same_numbers.py)
  set_tests_properties(python_module_tests python_example python_same_numbers PROPERTIES
                       ENVIRONMENT "${_env}" TIMEOUT 300)
endif()
