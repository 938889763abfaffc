strata_add_test(test_pose_factors test_pose_factors.cpp)
# The replay driver of the pose-graph files lives in frontends/datasets.
if(TARGET strata_frontends_datasets)
  strata_add_test(test_pose_graph_io test_pose_graph_io.cpp LIBS strata_frontends_datasets)
endif()
