# lidarad_model: LibTorch agents. Depends on lidarad_core and LibTorch, never on SUMO.
file(GLOB LIDARAD_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lidarad_model STATIC ${LIDARAD_MODEL_SOURCES})
target_link_libraries(lidarad_model PUBLIC lidarad_core ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp)
target_compile_options(lidarad_model PRIVATE ${LIDARAD_WARNINGS})
# Every translation unit including torch/torch.h costs ~15-20 s on 2 cores: precompile it once.
target_precompile_headers(lidarad_model PRIVATE <torch/torch.h>)
