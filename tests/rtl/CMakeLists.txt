# Independent-simulator checks of the RTL on one set of host-port vectors
# (format in make_vectors.cpp): Icarus Verilog beside Verilator and the HLS
# model, and the same Icarus bench on yosys's iCE40 netlist of the core, so
# that the SPRAM and DSP mapping and the synthesised logic are checked
# against the RTL's outputs.
find_program(IVERILOG iverilog REQUIRED)
find_program(VVP vvp REQUIRED)
find_program(YOSYS yosys REQUIRED)

add_executable(lw_make_vectors make_vectors.cpp)
target_link_libraries(lw_make_vectors PRIVATE lockworm_engine lockworm_warnings)

set(check_script ${CMAKE_CURRENT_SOURCE_DIR}/check_vectors.cmake)
set(bench ${CMAKE_CURRENT_SOURCE_DIR}/tb_lw_engine.sv)

# The RTL under Icarus on four networks (one neuron, small, saturating, 60
# neurons): a four-state simulator with its own scheduler, so an X on an
# output or a Verilator-specific evaluation order would show.
string(JOIN "|" rtl_sources ${bench} ${LOCKWORM_RTL_CORE_SOURCES})
add_test(NAME rtl_icarus
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:lw_make_vectors> -DSUITE=rtl
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/icarus -DIVERILOG=${IVERILOG} -DVVP=${VVP} -DSIM=icarus
                 -DINCLUDE=${LOCKWORM_RTL_DIR} "-DSOURCES=${rtl_sources}" -P ${check_script})
set_tests_properties(rtl_icarus PROPERTIES LABELS "unit")

# The post-synthesis netlist, built with the other targets (synthesis takes
# about 20 s, and only reruns when the core changes) rather than inside the
# test, so the test costs only the gate-level simulation.
set(netlist ${CMAKE_CURRENT_BINARY_DIR}/lw_engine_ice40.v)
set(netlist_stat ${CMAKE_CURRENT_BINARY_DIR}/lw_engine_ice40.stat)
string(JOIN " " yosys_sources ${LOCKWORM_RTL_CORE_SOURCES})
add_custom_command(
  OUTPUT ${netlist} ${netlist_stat}
  COMMAND ${YOSYS} -q -l ${CMAKE_CURRENT_BINARY_DIR}/lw_engine_ice40.log
          -p "read_verilog -sv -I${LOCKWORM_RTL_DIR} ${yosys_sources}; synth_ice40 -top lw_engine -dsp -spram; tee -q -o ${netlist_stat} stat; write_verilog -noattr ${netlist}.tmp"
  COMMAND ${CMAKE_COMMAND} -E rename ${netlist}.tmp ${netlist}
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/lw_engine_ice40.log
  DEPENDS ${LOCKWORM_RTL_CORE_SOURCES} ${LOCKWORM_RTL_DIR}/lw_formats.svh
  COMMENT "yosys synth_ice40 of lw_engine (for the gate-level check)"
  VERBATIM)
add_custom_target(lw_engine_ice40_netlist ALL DEPENDS ${netlist} ${netlist_stat})

# yosys's simulation models of the iCE40 cells. yosys-config ships in
# Debian's yosys-dev, which may be absent; the models sit in the data folder
# next to the yosys binary either way.
find_program(YOSYS_CONFIG yosys-config)
set(yosys_datdir "")
if(YOSYS_CONFIG)
  execute_process(COMMAND ${YOSYS_CONFIG} --datdir OUTPUT_VARIABLE yosys_datdir OUTPUT_STRIP_TRAILING_WHITESPACE)
endif()
get_filename_component(yosys_bindir ${YOSYS} DIRECTORY)
find_file(LOCKWORM_ICE40_CELLS_SIM cells_sim.v
          HINTS ${yosys_datdir}/ice40 ${yosys_bindir}/../share/yosys/ice40
          NO_DEFAULT_PATH REQUIRED)

# cells_sim.v needs NO_ICE40_DEFAULT_ASSIGNMENTS under Icarus 11: otherwise
# it gives input ports default values (`input A = 1'b0`), which Icarus 11
# cannot parse; the netlist connects every port, so nothing relies on them.
# The SPRAM model's one quirk, DATAOUT going X during a write where yosys's
# mapping (ice40/spram.txt) assumes the output holds, cannot show here: the
# engine never uses the entry read data in a cycle after it wrote an entry.
string(JOIN "|" gate_sources ${bench} ${netlist} ${LOCKWORM_ICE40_CELLS_SIM})
add_test(NAME rtl_ice40_gates
         COMMAND ${CMAKE_COMMAND} -DGENERATOR=$<TARGET_FILE:lw_make_vectors> -DSUITE=gate
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/gates -DIVERILOG=${IVERILOG} -DVVP=${VVP} -DSIM=gate
                 -DINCLUDE=${LOCKWORM_RTL_DIR} "-DSOURCES=${gate_sources}" -DDEFINES=NO_ICE40_DEFAULT_ASSIGNMENTS
                 -DNETLIST=${netlist} -DSTAT=${netlist_stat} "-DREQUIRE_CELLS=SB_SPRAM256KA|SB_MAC16"
                 -P ${check_script})
set_tests_properties(rtl_ice40_gates PROPERTIES LABELS "unit")
