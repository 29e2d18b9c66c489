# lidarad_networks: procedural block generator and importers that write SUMO nets. Depends on
# lidarad_core and SUMO's netconvert, not on lidarad_cosim.
file(GLOB LIDARAD_NETWORKS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lidarad_networks STATIC ${LIDARAD_NETWORKS_SOURCES})
target_link_libraries(lidarad_networks PUBLIC lidarad_core PRIVATE tinyxml2::tinyxml2 nlohmann_json::nlohmann_json)
target_compile_definitions(lidarad_networks PRIVATE
  LIDARAD_NETCONVERT_BINARY="${NETCONVERT_BINARY}" LIDARAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(lidarad_networks PRIVATE ${LIDARAD_WARNINGS})
