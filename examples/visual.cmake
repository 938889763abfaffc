# Visual frontend: KLT tracking with brightness LUT and visual health on EuRoC-layout folders.
if(TARGET strata_frontends_visual)
  strata_add_example(track_features visual/track_features.cpp LIBS strata_frontends_visual strata_frontends_camera)
endif()
