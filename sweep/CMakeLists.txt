# lockworm sweep: sweep files, the local pool of `lockworm run` processes,
# sharing the runs across mpirun's ranks, the aggregated table.
add_library(lockworm_sweep STATIC sweep_file.cpp sweep.cpp table.cpp world.cpp)
target_include_directories(lockworm_sweep PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_sweep PUBLIC lockworm_scene PRIVATE lockworm_run lockworm_tables lockworm_warnings)
# Open MPI (Debian's libopenmpi-dev) when found: under mpirun the runs are
# shared across the ranks. Without it a sweep runs on this machine only.
# The C API from C++ (the project has no C language): MPI's deprecated C++
# bindings are left out.
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_link_libraries(lockworm_sweep PRIVATE MPI::MPI_CXX)
  target_compile_definitions(lockworm_sweep PRIVATE LOCKWORM_HAVE_MPI)
  message(STATUS "lockworm sweep: with MPI ${MPI_CXX_VERSION}")
else()
  message(STATUS "lockworm sweep: without MPI (install libopenmpi-dev to share sweeps across mpirun's ranks)")
endif()
# For the tests: whether mpirun can share a sweep.
set(LOCKWORM_SWEEP_MPI ${MPI_CXX_FOUND} PARENT_SCOPE)
