strata_add_example(pose_graph pose_graph.cpp)
