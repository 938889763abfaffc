# Inputs the fuzz targets (fuzz/) found crashing or accepted wrongly, each now refused with an
# InputError: run in the normal suite, with any compiler.
if(NOT TARGET strata_frontends_fusion OR NOT TARGET strata_frontends_camera)
  return()
endif()
strata_add_test(test_fuzz_regressions test_fuzz_regressions.cpp LIBS strata_frontends_fusion strata_frontends_camera)
