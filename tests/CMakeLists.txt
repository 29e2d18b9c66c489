# One GoogleTest executable per source folder; each *_test.cpp mirrors one source file.
include(GoogleTest)

function(lidarad_test_suite name glob)
  file(GLOB sources CONFIGURE_DEPENDS ${glob})
  if(NOT sources)
    return()
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${LIDARAD_WARNINGS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE LIDARAD_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  # every test runs in its own process (one libsumo per process), with SUMO's data found
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120
    PROPERTIES TIMEOUT ${LIDARAD_TEST_TIMEOUT} ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
endfunction()

lidarad_test_suite(core_tests ${CMAKE_CURRENT_SOURCE_DIR}/core/*_test.cpp lidarad_core yaml-cpp)
lidarad_test_suite(cosim_tests ${CMAKE_CURRENT_SOURCE_DIR}/cosim/*_test.cpp lidarad_cosim lidarad_networks)
lidarad_test_suite(networks_tests ${CMAKE_CURRENT_SOURCE_DIR}/networks/*_test.cpp lidarad_networks lidarad_cosim)
if(LIDARAD_BUILD_MODEL)
  lidarad_test_suite(model_tests ${CMAKE_CURRENT_SOURCE_DIR}/model/*_test.cpp lidarad_model)
  if(TARGET model_tests)
    target_precompile_headers(model_tests PRIVATE <torch/torch.h>)
  endif()
  lidarad_test_suite(apps_tests ${CMAKE_CURRENT_SOURCE_DIR}/apps/*_test.cpp lidarad_app_lib)
  # bev_video_test.cpp decodes the video it made
  target_include_directories(apps_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(apps_tests PRIVATE ${OpenCV_LIBS})
  # import_cli_test.cpp runs the built program
  target_compile_definitions(apps_tests PRIVATE LIDARAD_BIN="$<TARGET_FILE:lidarad>")
  add_dependencies(apps_tests lidarad)
endif()
# the experiment layer (analysis/, Debian's python3): one ctest entry per file, running real
# `lidarad train` / `eval` through the runner
if(LIDARAD_BUILD_MODEL)
  file(GLOB LIDARAD_ANALYSIS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/analysis/test_*.py)
  foreach(test ${LIDARAD_ANALYSIS_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME analysis.${name} COMMAND /usr/bin/python3 -m unittest -v ${name}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/analysis)
    set_tests_properties(analysis.${name} PROPERTIES TIMEOUT ${LIDARAD_TEST_TIMEOUT} ENVIRONMENT
      "SUMO_HOME=/usr/share/sumo;LIDARAD_BIN=$<TARGET_FILE:lidarad>;LIDARAD_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
# untrusted inputs given to the built program (docs/safety.md)
lidarad_test_suite(safety_tests ${CMAKE_CURRENT_SOURCE_DIR}/safety/*_test.cpp lidarad_cosim lidarad_networks)
target_compile_definitions(safety_tests PRIVATE LIDARAD_BIN="$<TARGET_FILE:lidarad>")
add_dependencies(safety_tests lidarad)
if(LIDARAD_BUILD_MODEL)
  target_compile_definitions(safety_tests PRIVATE LIDARAD_WITH_MODEL=1)  # lidarad train exists
endif()
