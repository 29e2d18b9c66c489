# lidarad_model: LibTorch agents. Depends on lidarad_core and LibTorch, never on SUMO.
file(GLOB LIDARAD_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(lidarad_model STATIC ${LIDARAD_MODEL_SOURCES})
target_link_libraries(lidarad_model PUBLIC lidarad_core ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json yaml-cpp)
# -fopenmp-simd: honour `#pragma omp simd` in the hand-written kernels (wm_nn.cpp) without OpenMP threads
target_compile_options(lidarad_model PRIVATE ${LIDARAD_WARNINGS} -fopenmp-simd)
# Every translation unit including torch/torch.h costs ~15-20 s on 2 cores: precompile it once.
target_precompile_headers(lidarad_model PRIVATE <torch/torch.h>)

# oneDNN (Debian libdnnl-dev) for the world models' linear layers (model/wm_nn.cpp: why)
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.h)
find_library(DNNL_LIBRARY NAMES dnnl)
if(DNNL_INCLUDE_DIR AND DNNL_LIBRARY)
  target_include_directories(lidarad_model PRIVATE ${DNNL_INCLUDE_DIR})
  target_link_libraries(lidarad_model PUBLIC ${DNNL_LIBRARY})
  target_compile_definitions(lidarad_model PRIVATE LIDARAD_HAVE_DNNL)
  message(STATUS "lidarad: world-model linear layers use oneDNN (${DNNL_LIBRARY})")
else()
  message(STATUS "lidarad: oneDNN not found (libdnnl-dev); world-model linear layers use LibTorch")
endif()

# fused_adam.cpp's loop calls std::sqrt, which vectorises only without errno (nothing here reads errno)
set_source_files_properties(fused_adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno SKIP_PRECOMPILE_HEADERS ON)
