# The lockworm command-line program (build/bin/lockworm).
add_executable(lockworm main.cpp)
target_link_libraries(lockworm PRIVATE lockworm_run lockworm_report lockworm_study CLI11::CLI11 lockworm_warnings)
# lockworm --version prints the project version.
target_compile_definitions(lockworm PRIVATE LOCKWORM_VERSION="${PROJECT_VERSION}")
