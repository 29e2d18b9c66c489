# lidarad_cosim: SUMO traffic backends, road map, ODE ego, LiDAR, the driving task and the
# rule-based driver. Never depends on LibTorch.
file(GLOB LIDARAD_COSIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lidarad_cosim STATIC ${LIDARAD_COSIM_SOURCES})
target_include_directories(lidarad_cosim SYSTEM PUBLIC ${SUMO_INCLUDE_DIR})
target_link_libraries(lidarad_cosim PUBLIC lidarad_core Eigen3::Eigen PkgConfig::ODE yaml-cpp
  tinyxml2::tinyxml2 spdlog::spdlog nlohmann_json::nlohmann_json ${SUMO_LIBSUMO} ${SUMO_LIBTRACI})
target_compile_definitions(lidarad_cosim PUBLIC
  LIDARAD_SUMO_BINARY="${SUMO_BINARY}" LIDARAD_NETCONVERT_BINARY="${NETCONVERT_BINARY}"
  LIDARAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(lidarad_cosim PRIVATE ${LIDARAD_WARNINGS})
