# A run of a scene: the rig (physics, engine, closed loop), the loop, the
# output writers, checkpoints and WCON.
# Write-then-rename on its own: the report writes its page with it too.
add_library(lockworm_atomic_file STATIC atomic_file.cpp)
target_include_directories(lockworm_atomic_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_atomic_file PRIVATE lockworm_warnings)

add_library(lockworm_run STATIC rig.cpp run.cpp checkpoint.cpp wcon.cpp writer.cpp)
target_include_directories(lockworm_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_run PUBLIC lockworm_scene lockworm_bridge lockworm_analysis lockworm_atomic_file
                      PRIVATE lockworm_engine lockworm_warnings)
