# The iCEBreaker board top: its sources (for the SPI link test's Verilator
# model in tests/fpga), lint and Icarus checks, a yosys smoke test of the
# core's resource mapping, and the bitstream flow (target `bitstream`, not
# part of `all`; outputs under ${CMAKE_BINARY_DIR}/fpga).
cmake_path(GET CMAKE_CURRENT_SOURCE_DIR PARENT_PATH fpga_rtl_dir)
set(fpga_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/lw_spi_slave.sv
    ${CMAKE_CURRENT_SOURCE_DIR}/lw_ice40_top.sv)
# Two directory levels below the top: a global property reaches tests/fpga.
set_property(GLOBAL PROPERTY LOCKWORM_RTL_FPGA_SOURCES ${fpga_sources})

set(LOCKWORM_FPGA_TARGET_MHZ 24 CACHE STRING "Clock the bitstream flow asks nextpnr to meet (MHz)")
option(LOCKWORM_FPGA_PLL "Run the board design at 24 MHz from the PLL (OFF: the 12 MHz oscillator directly)" ON)

add_test(NAME rtl_fpga_lint
         COMMAND ${VERILATOR_BIN} --lint-only -Wall -GUsePll=0 --top-module lw_ice40_top -I${fpga_rtl_dir}
                 ${fpga_rtl_dir}/lint.vlt ${LOCKWORM_RTL_CORE_SOURCES} ${fpga_sources})
set_tests_properties(rtl_fpga_lint PROPERTIES LABELS "unit")

find_program(IVERILOG_BIN iverilog)
if(IVERILOG_BIN)
  add_test(NAME rtl_fpga_icarus
           COMMAND ${IVERILOG_BIN} -g2012 -I${fpga_rtl_dir} -s lw_ice40_top -Plw_ice40_top.UsePll=0 -o ${CMAKE_CURRENT_BINARY_DIR}/lw_ice40_top.vvp
                   ${LOCKWORM_RTL_CORE_SOURCES} ${fpga_sources})
  set_tests_properties(rtl_fpga_icarus PROPERTIES LABELS "unit")
endif()

find_program(YOSYS_BIN yosys)
find_program(NEXTPNR_ICE40_BIN nextpnr-ice40)
find_program(ICEPACK_BIN icepack)
find_package(Python3 COMPONENTS Interpreter)
if(NOT YOSYS_BIN)
  message(STATUS "yosys not found: no fpga-smoke test and no bitstream target")
  return()
endif()

# Smoke check: the core alone through synth_ice40 (about 15 s). It must use
# all four SPRAM blocks for the connection list's two banks (otherwise it
# would fall back to EBR and not fit), DSPs for the multipliers (seven at the
# default widths: one per stream lane, four in the neuron finish, one in the
# muscle finish), and fit the device counts.
string(JOIN " " core_list ${LOCKWORM_RTL_CORE_SOURCES})
string(JOIN " " top_list ${fpga_sources})
set(smoke_script
    "read_verilog -sv -I${fpga_rtl_dir} ${core_list}"
    "synth_ice40 -top lw_engine -dsp -spram"
    "tee -o ${CMAKE_CURRENT_BINARY_DIR}/core-stat.txt stat"
    "select -assert-count 4 t:SB_SPRAM256KA"
    "select -assert-min 1 t:SB_MAC16"
    "select -assert-max 8 t:SB_MAC16"
    "select -assert-max 30 t:SB_RAM40_4K"
    "select -assert-max 5280 t:SB_LUT4"
    "select -assert-max 5280 t:SB_DFF*")
string(JOIN "; " smoke_script ${smoke_script})
add_test(NAME fpga_synth_core
         COMMAND ${YOSYS_BIN} -q -l ${CMAKE_CURRENT_BINARY_DIR}/core-synth.log -p "${smoke_script}")
# The board top with its PLL must parse and elaborate in yosys as well.
add_test(NAME fpga_yosys_top
         COMMAND ${YOSYS_BIN} -q -p "read_verilog -lib -specify +/ice40/cells_sim.v; read_verilog -sv -I${fpga_rtl_dir} ${core_list} ${top_list}; chparam -set UsePll 1 lw_ice40_top; hierarchy -check -top lw_ice40_top")
set_tests_properties(fpga_synth_core fpga_yosys_top PROPERTIES LABELS "fpga-smoke" TIMEOUT 300)

if(NOT NEXTPNR_ICE40_BIN OR NOT ICEPACK_BIN OR NOT Python3_Interpreter_FOUND)
  message(STATUS "nextpnr-ice40, icepack or python3 not found: no bitstream target")
  return()
endif()

set(out ${CMAKE_BINARY_DIR}/fpga)
file(MAKE_DIRECTORY ${out})
if(LOCKWORM_FPGA_PLL)
  set(USE_PLL 1)
  set(clock_mhz 24)
else()
  set(USE_PLL 0)
  set(clock_mhz 12)
endif()
set(RTL_DIR ${fpga_rtl_dir})
set(OUT_DIR ${out})
string(JOIN " " SOURCES ${LOCKWORM_RTL_CORE_SOURCES} ${fpga_sources})
configure_file(synth.ys.in ${out}/synth.ys @ONLY)
set(report_py ${CMAKE_CURRENT_SOURCE_DIR}/report.py)
# The cycle formula comes from the HLS library, the engine's reference.
add_executable(lw_fpga_step_cycles EXCLUDE_FROM_ALL step_cycles.cpp)
target_link_libraries(lw_fpga_step_cycles PRIVATE lockworm_hls lockworm_warnings)
set(pcf ${CMAKE_CURRENT_SOURCE_DIR}/icebreaker.pcf)

add_custom_command(
  OUTPUT ${out}/lw_ice40_top.json ${out}/yosys-stat.json ${out}/yosys.log ${out}/synth-time.json
  COMMAND ${Python3_EXECUTABLE} ${report_py} time ${out}/synth-time.json --
          ${YOSYS_BIN} -q -l ${out}/yosys.log -s ${out}/synth.ys
  DEPENDS ${LOCKWORM_RTL_CORE_SOURCES} ${fpga_rtl_dir}/lw_formats.svh ${fpga_sources} ${out}/synth.ys
  COMMENT "yosys synth_ice40 lw_ice40_top"
  VERBATIM)
# --timing-allow-fail: a missed target still gives a bitstream and a report;
# report.py fails the build only if fmax is below the clock actually used.
add_custom_command(
  OUTPUT ${out}/lw_ice40_top.asc ${out}/nextpnr-report.json ${out}/pnr-time.json
  COMMAND ${Python3_EXECUTABLE} ${report_py} time ${out}/pnr-time.json --
          ${NEXTPNR_ICE40_BIN} --up5k --package sg48 --pcf ${pcf} --json ${out}/lw_ice40_top.json
          --asc ${out}/lw_ice40_top.asc --freq ${LOCKWORM_FPGA_TARGET_MHZ} --report ${out}/nextpnr-report.json
          --timing-allow-fail -q -l ${out}/nextpnr.log
  DEPENDS ${out}/lw_ice40_top.json ${pcf}
  COMMENT "nextpnr-ice40 place and route (about a minute)"
  VERBATIM)
add_custom_command(
  OUTPUT ${out}/lw_ice40_top.bin ${out}/pack-time.json
  COMMAND ${Python3_EXECUTABLE} ${report_py} time ${out}/pack-time.json --
          ${ICEPACK_BIN} ${out}/lw_ice40_top.asc ${out}/lw_ice40_top.bin
  DEPENDS ${out}/lw_ice40_top.asc
  COMMENT "icepack lw_ice40_top.bin"
  VERBATIM)
add_custom_command(
  OUTPUT ${out}/report.json
  COMMAND ${Python3_EXECUTABLE} ${report_py} report --out ${out}/report.json
          --yosys-stat ${out}/yosys-stat.json --yosys-log ${out}/yosys.log
          --nextpnr-report ${out}/nextpnr-report.json
          --times ${out}/synth-time.json ${out}/pnr-time.json ${out}/pack-time.json
          --clock-mhz ${clock_mhz} --target-mhz ${LOCKWORM_FPGA_TARGET_MHZ}
          --step-cycles $<TARGET_FILE:lw_fpga_step_cycles>
  DEPENDS ${out}/lw_ice40_top.bin ${out}/nextpnr-report.json ${out}/yosys-stat.json ${report_py}
          lw_fpga_step_cycles
  COMMENT "fpga/report.json"
  VERBATIM)
add_custom_target(bitstream DEPENDS ${out}/lw_ice40_top.bin ${out}/report.json)
