# The RTL: source lists for Verilator (bridge/), Icarus and yosys (tests/,
# rtl/fpga/), and the lint check.
set(LOCKWORM_RTL_DIR ${CMAKE_CURRENT_SOURCE_DIR} PARENT_SCOPE)
set(LOCKWORM_RTL_CORE_SOURCES
    ${CMAKE_CURRENT_SOURCE_DIR}/lw_engine.sv
    ${CMAKE_CURRENT_SOURCE_DIR}/lw_ram_1r1w.sv
    ${CMAKE_CURRENT_SOURCE_DIR}/lw_spram.sv)
set(LOCKWORM_RTL_CORE_SOURCES ${LOCKWORM_RTL_CORE_SOURCES} PARENT_SCOPE)
set(LOCKWORM_RTL_LINT_CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/lint.vlt PARENT_SCOPE)

find_program(VERILATOR_BIN verilator REQUIRED)
add_test(NAME rtl_lint
         COMMAND ${VERILATOR_BIN} --lint-only -Wall --top-module lw_engine -I${CMAKE_CURRENT_SOURCE_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/lint.vlt ${LOCKWORM_RTL_CORE_SOURCES})
set_tests_properties(rtl_lint PROPERTIES LABELS "unit")
# The same at non-default fraction bits: the narrow setting the second
# Verilator model is built at (bridge/), and the widest corner allowed.
foreach(q "6;10" "12;19")
  list(GET q 0 vfrac)
  list(GET q 1 kfrac)
  add_test(NAME rtl_lint_v${vfrac}_k${kfrac}
           COMMAND ${VERILATOR_BIN} --lint-only -Wall -GVFrac=${vfrac} -GKFrac=${kfrac} --top-module lw_engine
                   -I${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/lint.vlt ${LOCKWORM_RTL_CORE_SOURCES})
  set_tests_properties(rtl_lint_v${vfrac}_k${kfrac} PROPERTIES LABELS "unit")
endforeach()
# The RTL engine as a cycle-accurate C++ model, verilated once here into
# lockworm_rtl_model; every test and the program link it, so the model is
# built once. --x-assign/--x-initial unique let +verilator+rand+reset choose
# the value of every unreset bit, which the X-robustness tests rely on.
# -fno-dfg and compiling the model at -O3 take about 6 % off the host
# instructions per simulated cycle (docs/performance.md); no -march=native,
# so the installed program runs on any x86-64 machine.
# Verilator's generated code is not held to the project's warning flags.
add_library(lockworm_rtl_model STATIC)
verilate(lockworm_rtl_model
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lint.vlt ${LOCKWORM_RTL_CORE_SOURCES}
  TOP_MODULE lw_engine
  PREFIX Vlw_engine
  TRACE_FST
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  VERILATOR_ARGS -Wall --no-timing --x-assign unique --x-initial unique -O3 -fno-dfg)
# The same engine at non-default fraction bits (V Q7.6, K Q1.10), for the
# RTL-vs-HLS check away from the defaults: a second model in the same
# library, so the Verilator runtime is compiled once.
verilate(lockworm_rtl_model
  SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/lint.vlt ${LOCKWORM_RTL_CORE_SOURCES}
  TOP_MODULE lw_engine
  PREFIX Vlw_engine_v6k10
  TRACE_FST
  INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  VERILATOR_ARGS -Wall --no-timing --x-assign unique --x-initial unique -O3 -fno-dfg -GVFrac=6 -GKFrac=10)
# After the build type's -O2, so it wins; not in Debug builds (the
# sanitizer tree keeps its -O1).
target_compile_options(lockworm_rtl_model PRIVATE $<$<NOT:$<CONFIG:Debug>>:-O3>)
if(LOCKWORM_SANITIZE)
  # Verilator's bundled FST writer (gtkwave/fstapi.c) stores through
  # unaligned pointers by design; that is not our code to fix.
  target_compile_options(lockworm_rtl_model PRIVATE -fno-sanitize=alignment)
endif()

# Profile feedback: g++ lays out and inlines the model's code by the branch
# counts of a training run (rtl/profile_training.cpp: the closed loop's host
# traffic on random networks of the motor circuit's, the connectome's and
# the capacity's size). The Verilated model is a few long, branchy functions per clock
# edge, and the counts take about a quarter off the connectome-sized step
# (docs/performance.md). Only the machine code changes, so the model is
# the same to the bit, and every rtl test runs on the profiled one. The
# training copy lockworm_rtl_training compiles the model's own generated
# sources with -fprofile-generate (the same files, so that g++ matches
# each function's counts to it); the trainer's count files, written beside
# that copy's objects, are copied beside the model's, where -fprofile-use
# reads them. Only with g++ and optimisation: not in the sanitizer and
# fuzz trees. The model's objects are rebuilt when its sources change (the
# training runs first); a change to the trainer alone (or to the host port
# it drives) retrains, but the model keeps the older counts, which still
# match its code, until its next rebuild.
option(LOCKWORM_RTL_PROFILE "Compile the Verilated engine with profile feedback from a training run" ON)
if(LOCKWORM_RTL_PROFILE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT LOCKWORM_SANITIZE
   AND NOT CMAKE_BUILD_TYPE STREQUAL "Debug")
  add_library(lockworm_rtl_training STATIC)
  get_target_property(model_sources lockworm_rtl_model SOURCES)
  list(FILTER model_sources INCLUDE REGEX "[.]cpp$")
  target_sources(lockworm_rtl_training PRIVATE ${model_sources})
  foreach(property INCLUDE_DIRECTORIES INTERFACE_INCLUDE_DIRECTORIES COMPILE_DEFINITIONS COMPILE_OPTIONS
                   COMPILE_FEATURES LINK_LIBRARIES INTERFACE_LINK_LIBRARIES VERILATOR_TRACE VERILATOR_TRACE_FST)
    get_target_property(value lockworm_rtl_model ${property})
    if(value)
      set_property(TARGET lockworm_rtl_training PROPERTY ${property} "${value}")
    endif()
  endforeach()
  target_compile_options(lockworm_rtl_training PRIVATE -fprofile-generate -fprofile-update=single)
  add_executable(lw_rtl_profile_training profile_training.cpp ${PROJECT_SOURCE_DIR}/engine/rtl_host_port.cpp)
  target_link_libraries(lw_rtl_profile_training PRIVATE lockworm_rtl_training lockworm_hls -fprofile-generate)
  set(profile_stamp ${CMAKE_CURRENT_BINARY_DIR}/rtl_profile.stamp)
  add_custom_command(
    OUTPUT ${profile_stamp}
    COMMAND ${CMAKE_COMMAND} -DTRAINER=$<TARGET_FILE:lw_rtl_profile_training>
            -DOBJECTS=${CMAKE_CURRENT_BINARY_DIR}/CMakeFiles -DFROM=lockworm_rtl_training.dir
            -DTO=lockworm_rtl_model.dir -DSTAMP=${profile_stamp} -P ${CMAKE_CURRENT_SOURCE_DIR}/profile_copy.cmake
    DEPENDS lw_rtl_profile_training ${CMAKE_CURRENT_SOURCE_DIR}/profile_copy.cmake
    COMMENT "Training run of the Verilated engine for its profile feedback"
    VERBATIM)
  add_custom_target(lockworm_rtl_profile DEPENDS ${profile_stamp})
  add_dependencies(lockworm_rtl_model lockworm_rtl_profile)
  # -fprofile-partial-training: code the run never reached is still
  # optimised for speed, not for size.
  target_compile_options(lockworm_rtl_model PRIVATE -fprofile-use -fprofile-partial-training -Wno-missing-profile)
endif()

add_subdirectory(fpga)
