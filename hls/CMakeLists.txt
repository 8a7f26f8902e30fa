# The HLS kernels compiled by g++ (or clang, in the fuzz tree): the golden
# model and the `hls` backend. The Vitis HLS pragmas and loop labels are for
# that tool; the compiler is told to ignore them. As source options they come
# after the project's warnings, as clang needs (the last of -Wall and
# -Wno-... wins there).
add_library(lockworm_hls STATIC lw_engine.cpp lw_host_port.cpp random_image.cpp)
target_include_directories(lockworm_hls PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_hls PRIVATE lockworm_warnings)
set_source_files_properties(lw_engine.cpp lw_host_port.cpp random_image.cpp PROPERTIES
                            COMPILE_OPTIONS "-Wno-unknown-pragmas;-Wno-unused-label")
