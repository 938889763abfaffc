// A self-contained SVG report of a trajectory evaluation: top view (x–y) and side view (x–z) of
// ground truth and aligned estimate with grey error whiskers joining matched poses, the worst pose
// circled, and the position error over time with its RMSE.
#pragma once

#include <string>

#include <strata/frontends/datasets/trajectory_eval.hpp>

namespace strata::datasets {

std::string trajectoryPlotSvg(const EvaluationResult& r, const std::string& title);
void writeTrajectoryPlot(const std::string& path, const EvaluationResult& r, const std::string& title);

}  // namespace strata::datasets
