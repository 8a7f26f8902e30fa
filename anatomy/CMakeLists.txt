# The worm's named parts every stage shares: the 95 body-wall muscles and the
# neuron naming rules. No Eigen, no other project library.
add_library(lockworm_anatomy STATIC muscles.cpp neurons.cpp)
target_include_directories(lockworm_anatomy PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_anatomy PRIVATE lockworm_warnings)
