# The training run of the profiled build (rtl/CMakeLists.txt): clears the
# training model's old counts (g++ would add the new ones to them), runs
# the trainer, and copies each count file to where the same object of
# lockworm_rtl_model looks for it (its path with FROM replaced by TO).
file(GLOB_RECURSE old "${OBJECTS}/${FROM}/*.gcda")
if(old)
  file(REMOVE ${old})
endif()
execute_process(COMMAND "${TRAINER}" RESULT_VARIABLE result)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the profile training run ${TRAINER} failed: ${result}")
endif()
file(GLOB_RECURSE counts RELATIVE "${OBJECTS}/${FROM}" "${OBJECTS}/${FROM}/*.gcda")
if(NOT counts)
  message(FATAL_ERROR "the profile training run ${TRAINER} wrote no .gcda file under ${OBJECTS}/${FROM}")
endif()
foreach(count IN LISTS counts)
  string(REPLACE "${FROM}" "${TO}" target "${count}")
  get_filename_component(dir "${OBJECTS}/${TO}/${target}" DIRECTORY)
  file(MAKE_DIRECTORY "${dir}")
  file(COPY_FILE "${OBJECTS}/${FROM}/${count}" "${OBJECTS}/${TO}/${target}" ONLY_IF_DIFFERENT)
endforeach()
file(TOUCH "${STAMP}")
