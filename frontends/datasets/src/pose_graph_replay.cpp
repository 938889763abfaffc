#include <algorithm>
#include <strata/core/errors.hpp>
#include <strata/factors/prior_factor.hpp>
#include <strata/frontends/datasets/pose_graph_replay.hpp>
#include <unordered_map>

namespace strata::datasets {

namespace {

template <class T>
const std::vector<PoseEdge<T>>& edgesOf(const PoseGraphFile& f);
template <>
const std::vector<PoseEdge<SE2>>& edgesOf<SE2>(const PoseGraphFile& f) {
  return f.edges2;
}
template <>
const std::vector<PoseEdge<SE3>>& edgesOf<SE3>(const PoseGraphFile& f) {
  return f.edges3;
}

template <class T>
PoseGraphReplay::Step makeStep(const PoseGraphFile& file, const FactorGraph& factors, Key pose,
                               std::size_t index, const std::vector<std::size_t>& edges,
                               const Values& estimate, double prior_sigma) {
  PoseGraphReplay::Step step;
  step.pose = pose;
  const auto& all = edgesOf<T>(file);
  // Initial guess from the edge to the most recent earlier pose still in the estimate: the
  // odometry edge from the previous id when there is one.
  const PoseEdge<T>* best = nullptr;
  std::uint64_t best_other = 0;
  for (std::size_t e : edges) {
    const PoseEdge<T>& edge = all[e];
    const std::uint64_t other = X(edge.from) == pose ? edge.to : edge.from;
    if (X(other) == pose || !estimate.exists(X(other))) continue;
    if (!best || other > best_other) best = &edge, best_other = other;
  }
  if (index == 0) {
    const T first = file.vertices.exists(pose) ? file.vertices.at<T>(pose) : T();
    step.values.insert(pose, first);
    step.factors.emplace<PriorFactor<T>>(pose, first, NoiseModel::isotropic(T::kDim, prior_sigma));
  } else if (best) {
    const T& other = estimate.at<T>(X(best_other));
    // Z = T_from⁻¹ T_to: from the other pose, T_to = T_from Z or T_from = T_to Z⁻¹.
    step.values.insert(
        pose, X(best->from) == pose ? T(other * best->measured.inverse()) : T(other * best->measured));
  } else {
    throw InputError("pose " + keyName(pose) +
                     " has no edge to an earlier pose in the estimate, so it cannot be " +
                     "initialised in a one-pose-at-a-time replay, " + file.path);
  }
  for (std::size_t e : edges) {
    const PoseEdge<T>& edge = all[e];
    if ((X(edge.from) != pose && !estimate.exists(X(edge.from))) ||
        (X(edge.to) != pose && !estimate.exists(X(edge.to)))) {
      ++step.dropped_edges;
      continue;
    }
    step.factors.add(factors[e]);
  }
  return step;
}

}  // namespace

PoseGraphReplay::PoseGraphReplay(const PoseGraphFile& file, double prior_sigma)
    : file_(file), prior_sigma_(prior_sigma), poses_(file.poseKeys()), file_factors_(file.factors()) {
  std::unordered_map<Key, std::size_t> order;
  for (std::size_t i = 0; i < poses_.size(); ++i) order[poses_[i]] = i;
  edges_at_.resize(poses_.size());
  auto place = [&](std::size_t e, std::uint64_t from, std::uint64_t to) {
    edges_at_[std::max(order.at(X(from)), order.at(X(to)))].push_back(e);
  };
  for (std::size_t e = 0; e < file.edges2.size(); ++e) place(e, file.edges2[e].from, file.edges2[e].to);
  for (std::size_t e = 0; e < file.edges3.size(); ++e) place(e, file.edges3[e].from, file.edges3[e].to);
}

PoseGraphReplay::Step PoseGraphReplay::step(std::size_t i, const Values& estimate) const {
  if (file_.is3d)
    return makeStep<SE3>(file_, file_factors_, poses_.at(i), i, edges_at_.at(i), estimate, prior_sigma_);
  return makeStep<SE2>(file_, file_factors_, poses_.at(i), i, edges_at_.at(i), estimate, prior_sigma_);
}

std::vector<Key> PoseGraphReplay::earlierPoses(std::size_t i) const {
  const Key pose = poses_.at(i);
  std::vector<Key> keys;
  auto add = [&](std::uint64_t from, std::uint64_t to) {
    for (Key k : {X(from), X(to)})
      if (k != pose && std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  };
  for (std::size_t e : edges_at_.at(i)) {
    if (file_.is3d)
      add(file_.edges3[e].from, file_.edges3[e].to);
    else
      add(file_.edges2[e].from, file_.edges2[e].to);
  }
  return keys;
}

}  // namespace strata::datasets
