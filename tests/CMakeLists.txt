include(GoogleTest)

# One executable per suite; every suite links the libraries built once.
# LABELS: unit (fast, also run under the sanitizers) or system (whole runs).
function(lockworm_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main lockworm_warnings)
  gtest_discover_tests(${name} PROPERTIES LABELS "${T_LABELS}" DISCOVERY_TIMEOUT 60)
endfunction()

lockworm_test(test_springs   SOURCES physics/test_springs.cpp   LIBS lockworm_physics LABELS unit)
lockworm_test(test_fem       SOURCES physics/test_fem.cpp       LIBS lockworm_physics LABELS unit)
lockworm_test(test_contact   SOURCES physics/test_contact.cpp   LIBS lockworm_physics lockworm_cholmod LABELS unit)
lockworm_test(test_gait      SOURCES analysis/test_gait.cpp     LIBS lockworm_analysis LABELS unit)
lockworm_test(test_behaviour SOURCES analysis/test_behaviour.cpp LIBS lockworm_analysis LABELS unit)
lockworm_test(test_body      SOURCES physics/test_body.cpp      LIBS lockworm_physics LABELS unit)
lockworm_test(test_dynamics  SOURCES physics/test_dynamics.cpp  LIBS lockworm_physics LABELS unit)
lockworm_test(test_drag      SOURCES physics/test_drag.cpp      LIBS lockworm_physics LABELS unit)
lockworm_test(test_obstacles SOURCES physics/test_obstacles.cpp LIBS lockworm_physics LABELS unit)
lockworm_test(test_crawl     SOURCES physics/test_crawl.cpp     LIBS lockworm_analysis LABELS system)

# The command-line program end to end (also under the sanitizers).
add_test(NAME cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh $<TARGET_FILE:lockworm> ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(cli PROPERTIES LABELS "unit")
# lockworm sweep against single runs (docs/sweep.md): a grid of a short
# scene, resuming, failed runs, bad sweep files (about 10 s); and the same
# sweep under mpirun -n 2 giving the local pool's table (skipped only
# without mpirun).
add_test(NAME sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_test.sh $<TARGET_FILE:lockworm> ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(sweep PROPERTIES LABELS "unit")
add_test(NAME sweep_mpi COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/sweep_mpi_test.sh $<TARGET_FILE:lockworm> ${CMAKE_CURRENT_SOURCE_DIR}/cli)
set_tests_properties(sweep_mpi PROPERTIES LABELS "system" SKIP_RETURN_CODE 77)

# The neural engine: formats, RTL vs HLS equivalence, dynamics, the
# connectome (the real one on both engines is a system test: ~30 s).
lockworm_test(test_formats SOURCES neural/test_formats.cpp LIBS lockworm_hls LABELS unit)
target_compile_definitions(test_formats PRIVATE LOCKWORM_RTL_DIR="${LOCKWORM_RTL_DIR}")
lockworm_test(test_engine  SOURCES engine/test_engine.cpp  LIBS lockworm_engine LABELS unit)
lockworm_test(test_network SOURCES neural/test_network.cpp LIBS lockworm_neural LABELS unit)
# The fixed-point widths as a parameter: quantisation, the backend factory,
# rtl vs hls at V Q7.6 / K Q1.10, the scene key driver.engine_formats.
lockworm_test(test_engine_formats SOURCES engine/test_engine_formats.cpp
              LIBS lockworm_run lockworm_engine LABELS unit)
lockworm_test(test_float_backend SOURCES engine/test_float_backend.cpp LIBS lockworm_engine LABELS unit)
lockworm_test(test_connectome SOURCES neural/test_connectome.cpp LIBS lockworm_neural lockworm_physics LABELS unit)
lockworm_test(test_engine_connectome SOURCES engine/test_engine_connectome.cpp
              LIBS lockworm_run LABELS system)

# The RTL under a second simulator and as a synthesised netlist (tests/rtl),
# and the iCE40 board top's SPI host link (tests/fpga).
add_subdirectory(rtl)
add_subdirectory(fpga)

# The lockstep closed loop on every backend (2 s of rtl and hls bodies per
# circuit: a system test).
lockworm_test(test_closed_loop SOURCES bridge/test_closed_loop.cpp LIBS lockworm_run LABELS system)

# Experiments: ablation, stimuli and scene keys (unit); the example scenes
# end to end with their measured effect (system).
lockworm_test(test_stimuli SOURCES scene/test_stimuli.cpp scene/test_settings.cpp run/test_wcon.cpp LIBS lockworm_run LABELS unit)
# A stimulus kind in its own file: the plate vibration.
lockworm_test(test_vibration SOURCES stimuli/test_vibration.cpp LIBS lockworm_bridge lockworm_scene LABELS unit)
lockworm_test(test_checkpoint SOURCES run/test_checkpoint.cpp LIBS lockworm_run LABELS unit)
# run.format "hdf5": run.h5 against the CSV of the same scene, its attributes,
# its bytes from two runs, the errors (unit); and read back with Debian's
# h5py (h5py_check.py, Debian's /usr/bin/python3: python3-h5py is a Debian
# package for that interpreter only).
lockworm_test(test_hdf5 SOURCES run/test_hdf5.cpp LIBS lockworm_run lockworm_neural LABELS unit)
find_program(LOCKWORM_DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "Debian's Python, which has python3-h5py and python3-numpy (scripts/install-deps.sh)")
add_test(NAME hdf5_h5py COMMAND ${LOCKWORM_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run/h5py_check.py
                                $<TARGET_FILE:lockworm> ${CMAKE_CURRENT_SOURCE_DIR}/cli/neural-touch-control.json)
set_tests_properties(hdf5_h5py PROPERTIES LABELS "unit" SKIP_RETURN_CODE 77)
lockworm_test(test_obstacle_scene SOURCES scene/test_obstacle_scene.cpp LIBS lockworm_run LABELS unit)
lockworm_test(test_network_file SOURCES scene/test_network_file.cpp LIBS lockworm_scene LABELS unit)
target_compile_definitions(test_network_file PRIVATE LOCKWORM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/scene")
lockworm_test(test_experiments SOURCES run/test_experiments.cpp run/test_sensory_experiments.cpp
              LIBS lockworm_run LABELS system)
target_compile_definitions(test_experiments PRIVATE LOCKWORM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")

# `lockworm bench gait`'s sweep at its two ends, 3 s a load (about 5 s; the
# full sweep is `make gait`).
lockworm_test(test_gait_sweep SOURCES study/test_gait_sweep.cpp LIBS lockworm_study LABELS system)
lockworm_test(test_chemotaxis_assay SOURCES study/test_chemotaxis_assay.cpp LIBS lockworm_study LABELS system)
target_compile_definitions(test_gait_sweep PRIVATE LOCKWORM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_compile_definitions(test_chemotaxis_assay PRIVATE LOCKWORM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
lockworm_test(test_habituation_assay SOURCES study/test_habituation_assay.cpp LIBS lockworm_study LABELS system)
target_compile_definitions(test_habituation_assay PRIVATE LOCKWORM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
# `lockworm bench speed`'s table at a tiny duration (its structure, never its
# figures) and its option errors; skipped without the connectome tables.
add_test(NAME bench_speed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/study/bench_speed_test.sh $<TARGET_FILE:lockworm>
                                  ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(bench_speed PROPERTIES LABELS "unit" SKIP_RETURN_CODE 77)

# The browser report: its data encoding (unit), a real page in headless
# Chromium and the size budget (system).
add_subdirectory(report)

# Stability at the extremes: the matrix over dt, stiffness, damping,
# friction, gain, resolution and the neural extremes (tests/stability).
add_subdirectory(stability)

# make install into a scratch prefix: the installed program runs a shipped
# scene from its installed copy and finds the installed connectome tables.
# With the Python module: it is installed too, and imports from elsewhere.
if(TARGET lockworm_python)
  set(installed_python ${LOCKWORM_PYTHON_INSTALL_DIR} ${Python3_EXECUTABLE})
endif()
add_test(NAME install COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli/install_test.sh ${CMAKE_BINARY_DIR} ${LOCKWORM_CONNECTOME_DIR}
         ${installed_python})
set_tests_properties(install PROPERTIES LABELS system)

# The Python module (python/) against the program, under Debian's
# interpreter and pytest (tests/python). Not in the sanitize tree, which has
# no module.
if(TARGET lockworm_python)
  add_test(NAME python COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python PROPERTIES LABELS "python;system"
                       ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;LOCKWORM_CLI=$<TARGET_FILE:lockworm>")
endif()
