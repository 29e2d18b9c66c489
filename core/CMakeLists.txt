# lidarad_core: header-only types shared by cosim/ (no LibTorch) and model/ (no SUMO):
# the action, the observation spec and the transition record. It depends on nothing.
add_library(lidarad_core INTERFACE)
target_include_directories(lidarad_core INTERFACE ${PROJECT_SOURCE_DIR})
