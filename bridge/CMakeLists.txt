# Scene loading and the run loop (later: neural backends and the lockstep scheduler).
add_library(lockworm_bridge STATIC scene.cpp run.cpp)
target_include_directories(lockworm_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_bridge PUBLIC lockworm_physics nlohmann_json::nlohmann_json PRIVATE lockworm_warnings)
