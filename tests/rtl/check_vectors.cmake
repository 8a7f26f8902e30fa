# One independent-simulator check (run with cmake -P, see CMakeLists.txt):
# write a suite's vectors and the HLS and Verilator answers, replay the
# vectors under Icarus Verilog, and require all three output files of every
# case to be identical byte for byte.
#
# -D arguments (lists joined with '|', since ctest splits ';'):
#   GENERATOR  lw_make_vectors           SUITE    rtl | gate
#   WORK       folder for this test (emptied first)
#   IVERILOG, VVP                        SIM      output name (icarus, gate)
#   SOURCES    the bench, then the design's Verilog
#   INCLUDE    include folder            DEFINES  optional iverilog defines
#   NETLIST, REQUIRE_CELLS, STAT         optional: cells the netlist must
#              contain, and yosys's stat report to print

cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/icarus.cmake)

lockworm_require_args(check_vectors.cmake GENERATOR SUITE WORK IVERILOG VVP SIM SOURCES INCLUDE)
string(REPLACE "|" ";" sources "${SOURCES}")
string(REPLACE "|" ";" defines "${DEFINES}")
string(REPLACE "|" ";" require_cells "${REQUIRE_CELLS}")

# A synthesis that silently fell back to LUTs and EBR would still simulate
# correctly and prove nothing about the SPRAM and DSP mapping.
if(DEFINED NETLIST)
  if(NOT EXISTS "${NETLIST}")
    message(FATAL_ERROR "netlist ${NETLIST} missing: build the target lw_engine_ice40_netlist first")
  endif()
  file(READ "${NETLIST}" netlist_text)
  foreach(cell IN LISTS require_cells)
    string(REGEX MATCHALL "\n *${cell} " found "${netlist_text}")
    list(LENGTH found count)
    if(count EQUAL 0)
      message(FATAL_ERROR "netlist ${NETLIST} has no ${cell} cell: the mapping is not under test")
    endif()
    message(STATUS "netlist: ${count} x ${cell}")
  endforeach()
  if(DEFINED STAT AND EXISTS "${STAT}")
    file(STRINGS "${STAT}" stat_lines REGEX "^ +(Number of cells| +SB_)")
    foreach(line IN LISTS stat_lines)
      message(STATUS "yosys stat:${line}")
    endforeach()
  endif()
endif()

file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")

execute_process(COMMAND "${GENERATOR}" ${SUITE} "${WORK}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${GENERATOR} ${SUITE} failed (${rc})")
endif()

lockworm_icarus_compile("${IVERILOG}" "${INCLUDE}" "" "${defines}" "${sources}" "${WORK}/bench.vvp")

function(first_difference a b out)
  file(STRINGS "${a}" la)
  file(STRINGS "${b}" lb)
  list(LENGTH la na)
  list(LENGTH lb nb)
  set(i 0)
  while(i LESS na AND i LESS nb)
    list(GET la ${i} x)
    list(GET lb ${i} y)
    if(NOT x STREQUAL y)
      math(EXPR line "${i} + 1")
      set(${out} "first difference at output line ${line}: '${x}' against '${y}'" PARENT_SCOPE)
      return()
    endif()
    math(EXPR i "${i} + 1")
  endwhile()
  set(${out} "one output is a prefix of the other (${na} against ${nb} lines)" PARENT_SCOPE)
endfunction()

file(STRINGS "${WORK}/cases.txt" cases)
set(failed "")
foreach(c IN LISTS cases)
  set(mine "${WORK}/${c}.${SIM}.out")
  execute_process(COMMAND "${VVP}" -n "${WORK}/bench.vvp" "+vectors=${WORK}/${c}.vec" "+out=${mine}"
                  RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(NOT rc EQUAL 0 OR NOT EXISTS "${mine}")
    message(SEND_ERROR "${c}: vvp failed (${rc}):\n${log}")
    list(APPEND failed ${c})
    continue()
  endif()
  file(STRINGS "${mine}" lines)
  list(LENGTH lines n)
  set(ok TRUE)
  foreach(other verilator hls)
    execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files "${mine}" "${WORK}/${c}.${other}.out"
                    RESULT_VARIABLE differs)
    if(NOT differs EQUAL 0)
      first_difference("${mine}" "${WORK}/${c}.${other}.out" where)
      message(SEND_ERROR "${c}: ${SIM} differs from ${other} (${c}.${SIM}.out against ${c}.${other}.out), ${where}")
      set(ok FALSE)
    endif()
  endforeach()
  if(ok)
    message(STATUS "${c}: ${SIM}, verilator and hls agree on all ${n} output lines")
  else()
    list(APPEND failed ${c})
  endif()
endforeach()
if(failed)
  message(FATAL_ERROR "outputs differ or the bench failed for: ${failed} (files kept in ${WORK})")
endif()
