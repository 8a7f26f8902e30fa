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
