# Scene loading and the run loop (sine driver, or a circuit in closed loop).
add_library(lockworm_bridge STATIC scene.cpp scene_model.cpp obstacles.cpp stimuli.cpp wcon.cpp checkpoint.cpp run.cpp)
target_include_directories(lockworm_bridge PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_bridge PUBLIC lockworm_physics nlohmann_json::nlohmann_json
                      PRIVATE lockworm_neural lockworm_rtl lockworm_warnings)

# Networks in physical units, the connectome tables, and their compilation
# into the engine's fixed-point image.
add_library(lockworm_neural STATIC network.cpp csv.cpp connectome.cpp neural_backend.cpp float_backend.cpp
            circuits.cpp environment.cpp closed_loop.cpp)
target_include_directories(lockworm_neural PUBLIC ${PROJECT_SOURCE_DIR})
# physics: the 95 muscle names the neuromuscular table is checked against.
target_link_libraries(lockworm_neural PUBLIC lockworm_hls lockworm_physics PRIVATE lockworm_warnings)
# Where the published tables are read from (never copied into the project).
target_compile_definitions(lockworm_neural PUBLIC LOCKWORM_CONNECTOME_DIR="${LOCKWORM_CONNECTOME_DIR}")

# The RTL engine as a cycle-accurate C++ model, verilated once here into
# lockworm_rtl_model; every test and the program link it, so the model is
# built once. --x-assign/--x-initial unique let +verilator+rand+reset choose
# the value of every unreset bit, which the X-robustness tests rely on.
# Verilator's generated code is not held to the project's warning flags.
add_library(lockworm_rtl_model STATIC)
verilate(lockworm_rtl_model
  SOURCES ${LOCKWORM_RTL_LINT_CONFIG} ${LOCKWORM_RTL_CORE_SOURCES}
  TOP_MODULE lw_engine
  PREFIX Vlw_engine
  TRACE_FST
  INCLUDE_DIRS ${LOCKWORM_RTL_DIR}
  VERILATOR_ARGS -Wall --no-timing --x-assign unique --x-initial unique -O3)
# The same engine at non-default fraction bits (V Q7.6, K Q1.10), for the
# RTL-vs-HLS check away from the defaults: a second model in the same
# library, so the Verilator runtime is compiled once.
verilate(lockworm_rtl_model
  SOURCES ${LOCKWORM_RTL_LINT_CONFIG} ${LOCKWORM_RTL_CORE_SOURCES}
  TOP_MODULE lw_engine
  PREFIX Vlw_engine_v6k10
  TRACE_FST
  INCLUDE_DIRS ${LOCKWORM_RTL_DIR}
  VERILATOR_ARGS -Wall --no-timing --x-assign unique --x-initial unique -O3 -GVFrac=6 -GKFrac=10)
if(LOCKWORM_SANITIZE)
  # Verilator's bundled FST writer (gtkwave/fstapi.c) stores through
  # unaligned pointers by design; that is not our code to fix.
  target_compile_options(lockworm_rtl_model PRIVATE -fno-sanitize=alignment)
endif()

# The host-port driver of that model, and the backend factory (rtl, hls,
# float by name).
add_library(lockworm_rtl STATIC rtl_host_port.cpp backends.cpp)
target_include_directories(lockworm_rtl PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(lockworm_rtl SYSTEM PRIVATE ${VERILATOR_ROOT}/include)
target_link_libraries(lockworm_rtl PUBLIC lockworm_hls lockworm_neural PRIVATE lockworm_rtl_model lockworm_warnings)
