# Compiles one Icarus Verilog bench and runs it (cmake -P, see CMakeLists.txt);
# the test passes when the bench prints its PASS line.
#
# -D arguments (lists joined with '|', since ctest splits ';'):
#   IVERILOG, VVP   the tools          TOP      the bench's module
#   WORK            folder for this test (emptied first)
#   SOURCES         the bench, then the design's Verilog
#   INCLUDE         include folder     DEFINES  optional iverilog defines
#   PASS            the line the bench prints when every check held
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/../rtl/icarus.cmake)

lockworm_require_args(run_icarus.cmake IVERILOG VVP TOP WORK SOURCES INCLUDE PASS)
string(REPLACE "|" ";" sources "${SOURCES}")
string(REPLACE "|" ";" defines "${DEFINES}")
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
lockworm_icarus_compile("${IVERILOG}" "${INCLUDE}" ${TOP} "${defines}" "${sources}" "${WORK}/${TOP}.vvp")
execute_process(COMMAND ${VVP} -n ${WORK}/${TOP}.vvp RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
string(FIND "${out}" "${PASS}" found)
if(NOT rc EQUAL 0 OR found EQUAL -1)
  message(FATAL_ERROR "${TOP} did not pass (vvp exit ${rc})")
endif()
