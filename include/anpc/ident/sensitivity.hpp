#pragma once
// Residuals of the identifier over a data set and their exact Jacobian with respect to every
// weight, by forward sensitivities through time: S(k+1) = dz(k+1)/dz(k) S(k) + dz(k+1)/dw, with
// dz(k+1)/dz(k) the predictor's own step Jacobian and dz(k+1)/dw from the network's
// vector-Jacobian products. For the Levenberg-Marquardt optimiser (training.hpp).

#include <Eigen/Core>

#include "anpc/ident/model.hpp"
#include "anpc/ident/rollout.hpp"

namespace anpc::ident {

/// series-parallel: r = (O(k) - O*(k)) / sqrt(T) on the scaled outputs, the state taken from the
///                  measurements after every step (the context runs on);
/// parallel:        runs of `window` samples from the measured states and the series-parallel
///                  contexts (whose dependence on the weights is included);
///                  r = sqrt(w_c) (q_m - q)_c(k+1) / sqrt(T) on the raw poses.
/// 3T residuals; 1/2 |r|^2 is the mean loss. `jacobian` (3T x parameters) when given.
void residuals(const IdentifierModel& model, const PreparedSet& set, Configuration configuration,
               Eigen::Index window, const Eigen::Vector3d& pose_weights, Eigen::VectorXd& r,
               Eigen::MatrixXd* jacobian);

}  // namespace anpc::ident
