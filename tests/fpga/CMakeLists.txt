# The board top (rtl/fpga) verilated into its own model library, used only
# by the SPI link test: the engine inside is the same RTL as bridge/'s
# lockworm_rtl_model, but the top adds the SPI slave and the board's pins.
# Verilator's generated code is not held to the project's warning flags.
get_property(fpga_sources GLOBAL PROPERTY LOCKWORM_RTL_FPGA_SOURCES)
add_library(lockworm_rtl_fpga_model STATIC)
verilate(lockworm_rtl_fpga_model
  SOURCES ${LOCKWORM_RTL_LINT_CONFIG} ${LOCKWORM_RTL_CORE_SOURCES} ${fpga_sources}
  TOP_MODULE lw_ice40_top
  PREFIX Vlw_ice40_top
  INCLUDE_DIRS ${LOCKWORM_RTL_DIR}
  VERILATOR_ARGS -Wall --no-timing --x-assign unique --x-initial unique -O3 -GUsePll=0)

# The bit-level SPI master and the link protocol over that model.
add_library(lockworm_rtl_fpga STATIC spi_master.cpp)
target_include_directories(lockworm_rtl_fpga PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(lockworm_rtl_fpga SYSTEM PRIVATE ${VERILATOR_ROOT}/include)
target_link_libraries(lockworm_rtl_fpga PUBLIC lockworm_hls PRIVATE lockworm_rtl_fpga_model lockworm_warnings)

lockworm_test(test_spi_link SOURCES test_spi_link.cpp LIBS lockworm_rtl_fpga lockworm_hls LABELS unit)

# The SPI slave alone under Icarus Verilog, a four-state simulator with its
# own scheduler, on asynchronous 24 MHz and SCK clocks (tb_spi_slave.sv), and
# the same bench on yosys's iCE40 netlist of the slave, whose SCK-clocked
# flops map onto falling-edge and asynchronously cleared cells. The netlist
# is built with the other targets (about 6 s, rerun only when the slave
# changes). IVERILOG, VVP, YOSYS and LOCKWORM_ICE40_CELLS_SIM are found by
# tests/rtl.
set(slave_bench ${CMAKE_CURRENT_SOURCE_DIR}/tb_spi_slave.sv)
set(slave_rtl ${LOCKWORM_RTL_DIR}/lw_ram_1r1w.sv ${LOCKWORM_RTL_DIR}/fpga/lw_spi_slave.sv)
set(run_icarus ${CMAKE_CURRENT_SOURCE_DIR}/run_icarus.cmake)
string(JOIN "|" slave_sources ${slave_bench} ${slave_rtl})
add_test(NAME spi_slave_icarus
         COMMAND ${CMAKE_COMMAND} -DIVERILOG=${IVERILOG} -DVVP=${VVP} -DTOP=tb_spi_slave
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/icarus -DINCLUDE=${LOCKWORM_RTL_DIR}
                 "-DSOURCES=${slave_sources}" "-DPASS=tb_spi_slave: PASS" -P ${run_icarus})

set(slave_netlist ${CMAKE_CURRENT_BINARY_DIR}/lw_spi_slave_ice40.v)
string(JOIN " " slave_yosys_sources ${slave_rtl})
add_custom_command(
  OUTPUT ${slave_netlist}
  COMMAND ${YOSYS} -q -l ${CMAKE_CURRENT_BINARY_DIR}/lw_spi_slave_ice40.log
          -p "read_verilog -sv ${slave_yosys_sources}; synth_ice40 -top lw_spi_slave; write_verilog -noattr ${slave_netlist}.tmp"
  COMMAND ${CMAKE_COMMAND} -E rename ${slave_netlist}.tmp ${slave_netlist}
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/lw_spi_slave_ice40.log
  DEPENDS ${slave_rtl}
  COMMENT "yosys synth_ice40 of lw_spi_slave (for the gate-level check)"
  VERBATIM)
add_custom_target(lw_spi_slave_ice40_netlist ALL DEPENDS ${slave_netlist})
string(JOIN "|" slave_gate_sources ${slave_bench} ${slave_netlist} ${LOCKWORM_ICE40_CELLS_SIM})
add_test(NAME spi_slave_ice40_gates
         COMMAND ${CMAKE_COMMAND} -DIVERILOG=${IVERILOG} -DVVP=${VVP} -DTOP=tb_spi_slave
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/gates -DINCLUDE=${LOCKWORM_RTL_DIR}
                 "-DSOURCES=${slave_gate_sources}" -DDEFINES=NO_ICE40_DEFAULT_ASSIGNMENTS
                 "-DPASS=tb_spi_slave: PASS" -P ${run_icarus})
set_tests_properties(spi_slave_icarus spi_slave_ice40_gates PROPERTIES LABELS "unit")
