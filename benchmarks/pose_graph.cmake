strata_add_benchmark(bench_pose_graph pose_graph_vs_ceres.cpp LIBS Ceres::ceres)
