if(TARGET pose_graph)
  strata_add_test(test_pose_graph_program test_pose_graph_program.cpp)
  add_dependencies(test_pose_graph_program pose_graph)
endif()
