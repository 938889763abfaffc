// Explicit instantiations of the pose factors, so that their code is compiled (and warned on) once.
#include <strata/factors/between_factor.hpp>
#include <strata/factors/prior_factor.hpp>

namespace strata {
template class PriorFactor<SE3>;
template class PriorFactor<SE2>;
template class PriorFactor<SO3>;
template class PriorFactor<Eigen::Vector3d>;
template class BetweenFactor<SE3>;
template class BetweenFactor<SE2>;
template class BetweenFactor<SO3>;
template class BetweenFactor<Eigen::Vector3d>;
}  // namespace strata
