# The world outside the body that the senses read: one registered kind per
# file (touch, chemical, temperature, vibration), read from a scene through
# the registry (scene/reader.hpp is header-only).
add_library(lockworm_stimuli STATIC registry.cpp touch.cpp chemical.cpp temperature.cpp vibration.cpp)
target_include_directories(lockworm_stimuli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_stimuli PUBLIC lockworm_analysis lockworm_neural nlohmann_json::nlohmann_json
                      PRIVATE lockworm_warnings)
