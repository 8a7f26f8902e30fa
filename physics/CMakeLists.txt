# The worm physics core. Eigen-heavy stages live in separate translation units
# so that a change to one does not recompile the others.
add_library(lockworm_physics STATIC
  params.cpp
  obstacles.cpp
  body.cpp
  springs.cpp
  fem.cpp
  contact.cpp
  contact_operator.cpp
  block_cholesky.cpp
  forces.cpp
  model.cpp
  integrator.cpp
  sine_driver.cpp
)
target_include_directories(lockworm_physics PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_physics PUBLIC Eigen3::Eigen lockworm_anatomy PRIVATE lockworm_cholmod lockworm_warnings)
target_compile_options(lockworm_physics PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
