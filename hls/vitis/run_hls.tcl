# Vitis HLS synthesis of the lockworm neural engine kernel (hls/lw_engine.cpp).
# Not run by the project: Vitis HLS is not installed on its machines. Run from
# the repository root:   vitis_hls -f hls/vitis/run_hls.tcl
# Set LOCKWORM_PART to your device (default: a small Artix-7).

set part [expr {[info exists ::env(LOCKWORM_PART)] ? $::env(LOCKWORM_PART) : "xc7a35tcpg236-1"}]

open_project -reset build/vitis_lw_engine
set_top engine_step
add_files hls/lw_engine.cpp -cflags "-I. -std=c++17"
add_files hls/lw_formats.hpp
add_files hls/lw_engine.hpp

open_solution -reset solution1 -flow_target vivado
set_part $part
# The RTL twin closes at 24 MHz on an iCE40; a Xilinx part has headroom.
create_clock -period 10 -name default

csynth_design
export_design -format ip_catalog
exit
