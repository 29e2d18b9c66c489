# libFuzzer harnesses, one per parser of a file a user hands us (LIDARAD_FUZZ=ON, clang; see
# cmake/sanitizers.cmake and docs/safety.md). fuzz/run.sh runs them on seed corpora.
function(lidarad_fuzzer name)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE ${LIDARAD_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

lidarad_fuzzer(fuzz_scenario_yaml lidarad_cosim lidarad_networks)
lidarad_fuzzer(fuzz_road_map lidarad_cosim)
lidarad_fuzzer(fuzz_net_reader lidarad_networks)
lidarad_fuzzer(fuzz_track_log lidarad_core)
lidarad_fuzzer(fuzz_block_string lidarad_networks)
lidarad_fuzzer(fuzz_scenarionet_dump lidarad_networks)
if(LIDARAD_BUILD_MODEL)
  # agent option YAML and checkpoints are read by the LibTorch model library
  lidarad_fuzzer(fuzz_agent_options lidarad_app_lib)
  lidarad_fuzzer(fuzz_checkpoint lidarad_app_lib)
endif()
