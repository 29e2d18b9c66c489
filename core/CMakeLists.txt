# lidarad_core: header-only types shared by cosim/ (no LibTorch) and model/ (no SUMO):
# the action, the observation spec, the transition record and the OpenBLAS thread setter.
# It depends on nothing (dlsym is in glibc itself).
add_library(lidarad_core INTERFACE)
target_include_directories(lidarad_core INTERFACE ${PROJECT_SOURCE_DIR})
