# What the recorded run shows: the midline, its gait (frequency, wavelength,
# speed), curvature, and the responses to stimuli. One implementation for the
# run's summary, the study and the report.
add_library(lockworm_analysis STATIC behaviour.cpp gait.cpp responses.cpp)
target_include_directories(lockworm_analysis PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_analysis PUBLIC lockworm_physics Eigen3::Eigen PRIVATE lockworm_warnings)
