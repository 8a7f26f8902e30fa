# A run of a scene: the rig (physics, engine, closed loop), the loop, the
# output writers, checkpoints and WCON.
add_library(lockworm_run STATIC run.cpp checkpoint.cpp wcon.cpp)
target_include_directories(lockworm_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_run PUBLIC lockworm_scene lockworm_bridge lockworm_analysis
                      PRIVATE lockworm_engine lockworm_warnings)
