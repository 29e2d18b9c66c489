# lidarad_core: the types every library shares, cosim/ (no LibTorch), networks/ (no cosim) and
# model/ (no SUMO): the action, the observation spec, the transition record, the OpenBLAS thread
# setter (headers only), the error types and the track log of a replay (compiled here).
add_library(lidarad_core STATIC ${CMAKE_CURRENT_SOURCE_DIR}/error.cpp ${CMAKE_CURRENT_SOURCE_DIR}/track_log.cpp)
target_include_directories(lidarad_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lidarad_core PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(lidarad_core PRIVATE ${LIDARAD_WARNINGS})
