# The bad-input table over every example program (strata_add_example registers them).
if(NOT TARGET strata_frontends_datasets)
  return()
endif()
get_property(_programs GLOBAL PROPERTY STRATA_EXAMPLE_PROGRAMS)
if(NOT _programs)
  return()  # examples not built
endif()
string(REPLACE ";" "," _program_list "${_programs}")
strata_add_test(test_bad_input test_bad_input.cpp bad_input_table.cpp LIBS strata_frontends_datasets)
target_compile_definitions(test_bad_input PRIVATE STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  STRATA_EXAMPLE_PROGRAMS="${_program_list}")
add_dependencies(test_bad_input ${_programs})
if(TARGET vlio_run AND TARGET simulate)
  strata_add_test(test_vlio_faults test_vlio_faults.cpp LIBS strata_frontends_datasets)
  add_dependencies(test_vlio_faults vlio_run simulate)
endif()
