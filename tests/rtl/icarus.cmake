# Shared by the Icarus Verilog checks run with cmake -P (check_vectors.cmake
# here, tests/fpga/run_icarus.cmake).

# Stops with a message naming the script when one of the -D arguments is missing.
function(lockworm_require_args script)
  foreach(var IN LISTS ARGN)
    if(NOT DEFINED ${var})
      message(FATAL_ERROR "${script}: -D${var}=... is required")
    endif()
  endforeach()
endfunction()

# Compiles `sources` (with optional top module `top` and iverilog defines
# `defines`, both lists) into `vvp`. Icarus 11 states two known limitations
# on every compile (DESIGN.md, tool notes); anything else it says is news and
# is shown.
function(lockworm_icarus_compile iverilog include top defines sources vvp)
  set(args "")
  foreach(d IN LISTS defines)
    list(APPEND args "-D${d}")
  endforeach()
  if(NOT top STREQUAL "")
    list(APPEND args -s ${top})
  endif()
  execute_process(
    COMMAND "${iverilog}" -g2012 -I "${include}" ${args} -o "${vvp}" ${sources}
    RESULT_VARIABLE rc OUTPUT_VARIABLE log ERROR_VARIABLE log)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "iverilog failed (${rc}):\n${log}")
  endif()
  string(REGEX REPLACE "[^\n]*(sorry: constant selects in always_|Case unique/unique0 qualities are ignored)[^\n]*\n?" ""
         unexpected "${log}")
  if(NOT unexpected STREQUAL "")
    message(STATUS "iverilog says:\n${unexpected}")
  endif()
endfunction()
