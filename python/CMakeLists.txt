# The Python module `lidarad` (docs/python.md): the compiled part `lidarad._core` (pybind11, this
# folder's *.cpp) and the pure-Python package python/lidarad/*.py, assembled in
# ${CMAKE_BINARY_DIR}/python/lidarad so that PYTHONPATH=${CMAKE_BINARY_DIR}/python imports it.
# Built with Debian's python3 (/usr/bin/python3, which has numpy), not whatever python3 is first
# on PATH; give -DPython_EXECUTABLE=... for another interpreter.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND OR NOT Python_FOUND)
  message(STATUS "lidarad: pybind11 or the Python headers not found; the Python module is not built "
                 "(Debian: apt-get install pybind11-dev python3-pybind11)")
  return()
endif()

# The module is a shared object that links the project's static libraries, so their code must be
# position independent (-fPIC; Debian's default -fPIE is not enough: thread-local variables).
foreach(lib lidarad_core lidarad_cosim lidarad_networks lidarad_model lidarad_app_lib)
  if(TARGET ${lib})
    get_target_property(type ${lib} TYPE)
    if(type STREQUAL "STATIC_LIBRARY")
      set_property(TARGET ${lib} PROPERTY POSITION_INDEPENDENT_CODE ON)
    endif()
  endif()
endforeach()

set(LIDARAD_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/lidarad)
file(GLOB LIDARAD_PYTHON_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no link-time optimisation (one translation unit gains nothing from it, and the link
# took longer); symbols hidden as pybind11 recommends
pybind11_add_module(lidarad_python_core MODULE NO_EXTRAS ${LIDARAD_PYTHON_BINDING_SOURCES})
set_target_properties(lidarad_python_core PROPERTIES OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${LIDARAD_PYTHON_PACKAGE_DIR} CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(lidarad_python_core PRIVATE lidarad_app_lib)
target_compile_options(lidarad_python_core PRIVATE ${LIDARAD_WARNINGS})
# only PyInit__core is exported: the static libraries' symbols stay inside the module
target_link_options(lidarad_python_core PRIVATE -Wl,--exclude-libs,ALL)

# the pure-Python files, copied next to the compiled module
file(GLOB LIDARAD_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lidarad/*.py)
set(copied)
foreach(py ${LIDARAD_PYTHON_FILES})
  get_filename_component(name ${py} NAME)
  add_custom_command(OUTPUT ${LIDARAD_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${py} ${LIDARAD_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${py} VERBATIM)
  list(APPEND copied ${LIDARAD_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(lidarad_python ALL DEPENDS ${copied} lidarad_python_core)

# Python tests (tests/python/test_*.py, unittest): one ctest entry per file, each in its own
# process (one libsumo per process). LIDARAD_BIN lets them run `lidarad eval` to compare with.
if(LIDARAD_BUILD_TESTS)
  file(GLOB LIDARAD_PYTHON_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
  set(python_test_env "SUMO_HOME=/usr/share/sumo;PYTHONPATH=${CMAKE_BINARY_DIR}/python;LIDARAD_BIN=$<TARGET_FILE:lidarad>;LIDARAD_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1;PYTHONDONTWRITEBYTECODE=1")
  if(LIDARAD_SANITIZE)
    # the interpreter is not instrumented: it gets the sanitizer runtime first (cmake/sanitizers.cmake);
    # no leak report, since CPython keeps its objects at exit by design
    string(APPEND python_test_env ";LD_PRELOAD=${LIDARAD_ASAN_RUNTIME};ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  foreach(test ${LIDARAD_PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python.${name} COMMAND ${Python_EXECUTABLE} -m unittest -v ${name}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python.${name} PROPERTIES TIMEOUT ${LIDARAD_TEST_TIMEOUT} ENVIRONMENT "${python_test_env}")
  endforeach()
endif()
