# The lidarad program. Everything except main.cpp goes into lidarad_app_lib so tests can call it.
file(GLOB LIDARAD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM LIDARAD_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
if(NOT LIDARAD_BUILD_MODEL)
  # without LibTorch: eval (idm-mobil, random), scenarios and import; no train, no --checkpoint
  list(REMOVE_ITEM LIDARAD_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/train.cpp
       ${CMAKE_CURRENT_SOURCE_DIR}/agent_factory.cpp ${CMAKE_CURRENT_SOURCE_DIR}/agent_policy.cpp)
endif()
add_library(lidarad_app_lib STATIC ${LIDARAD_APP_SOURCES})
target_link_libraries(lidarad_app_lib PUBLIC lidarad_cosim lidarad_networks CLI11::CLI11 ZLIB::ZLIB)
if(LIDARAD_BUILD_MODEL)
  target_link_libraries(lidarad_app_lib PUBLIC lidarad_model)
  target_compile_definitions(lidarad_app_lib PUBLIC LIDARAD_WITH_MODEL=1)
endif()
target_compile_options(lidarad_app_lib PRIVATE ${LIDARAD_WARNINGS})
add_executable(lidarad ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(lidarad PRIVATE lidarad_app_lib)
target_compile_options(lidarad PRIVATE ${LIDARAD_WARNINGS})
