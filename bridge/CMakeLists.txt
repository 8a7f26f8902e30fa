# The lockstep alone: body -> sensory encoder -> engine -> motor decoder -> body.
add_library(lockworm_bridge STATIC sensory_encoder.cpp closed_loop.cpp)
target_include_directories(lockworm_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_bridge PUBLIC lockworm_physics lockworm_neural lockworm_engine lockworm_stimuli
                      PRIVATE lockworm_warnings)
