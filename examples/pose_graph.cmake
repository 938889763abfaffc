# The incremental replay drives datasets::PoseGraphReplay (frontends/datasets).
if(TARGET strata_frontends_datasets)
  strata_add_example(pose_graph pose_graph.cpp LIBS strata_frontends_datasets)
endif()
