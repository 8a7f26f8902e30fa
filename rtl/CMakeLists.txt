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
add_subdirectory(fpga)
