#include <strata/frontends/fusion/map_relative_factor.hpp>

namespace strata::fusion {

MapRelativeFactor::MapRelativeFactor(Key anchor, const SE3& anchor_estimate,
                                     const PartialPoseFactor& registered)
    : Factor({anchor, registered.keys()[0]}),
      relative_(registered.keys()[0], anchor_estimate.inverse() * registered.measured(),
                registered.information()) {}

Values MapRelativeFactor::relativeValues(const Values& values, SE3* T_rel) const {
  *T_rel = values.at<SE3>(keys_[0]).inverse() * values.at<SE3>(keys_[1]);
  Values v;
  v.insert(keys_[1], *T_rel);
  return v;
}

double MapRelativeFactor::linearize(const Values& values, LinearizedFactor& out) const {
  SE3 T_rel;
  LinearizedFactor rel;
  const double cost = relative_.linearize(relativeValues(values, &T_rel), rel);
  out.b = rel.b;
  out.A.resize(rel.A.rows(), 12);
  out.A.leftCols<6>() = -rel.A * T_rel.inverse().Adj();
  out.A.rightCols<6>() = rel.A;
  return cost;
}

double MapRelativeFactor::error(const Values& values) const {
  SE3 T_rel;
  return relative_.error(relativeValues(values, &T_rel));
}

}  // namespace strata::fusion
