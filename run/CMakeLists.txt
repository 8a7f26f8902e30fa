# A run of a scene: the rig (physics, engine, closed loop), the loop, the
# output writers, checkpoints and WCON.
# Write-then-rename on its own: the report writes its page with it too.
add_library(lockworm_atomic_file STATIC atomic_file.cpp)
target_include_directories(lockworm_atomic_file PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_atomic_file PRIVATE lockworm_warnings)

# The table writers (CSV, float64 records, HDF5 datasets) and the HDF5
# reader on their own: the report reads a run's tables with them, and a
# sweep can write its own table without the rest of a run.
add_library(lockworm_tables STATIC writer.cpp hdf5.cpp)
target_include_directories(lockworm_tables PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_tables PRIVATE PkgConfig::HDF5 lockworm_warnings)

add_library(lockworm_run STATIC rig.cpp run.cpp checkpoint.cpp wcon.cpp)
target_include_directories(lockworm_run PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_run PUBLIC lockworm_scene lockworm_bridge lockworm_analysis lockworm_atomic_file
                      lockworm_tables PRIVATE lockworm_engine lockworm_warnings)
