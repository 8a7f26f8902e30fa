# The HLS kernels compiled by g++: the golden model and the `hls` backend.
# The Vitis HLS pragmas and loop labels are for that tool; g++ is told to
# ignore them.
add_library(lockworm_hls STATIC lw_engine.cpp lw_host_port.cpp random_image.cpp)
target_include_directories(lockworm_hls PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(lockworm_hls PRIVATE -Wno-unknown-pragmas -Wno-unused-label)
target_link_libraries(lockworm_hls PRIVATE lockworm_warnings)
