# The world outside the body that the senses read: timed touches and taps,
# the plate's chemical and thermal fields.
add_library(lockworm_stimuli STATIC environment.cpp touch.cpp)
target_include_directories(lockworm_stimuli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_stimuli PUBLIC Eigen3::Eigen PRIVATE lockworm_warnings)
