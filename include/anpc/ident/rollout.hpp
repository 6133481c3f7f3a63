#pragma once
// The identifier run over a stretch of data, with the loss of eq. 13 and its exact gradient with
// respect to every weight by back-propagation through time (the dynamic back-propagation of
// eqs. 14-22, carried through the context units and, in the parallel configuration, through the
// fed-back outputs and the composed pose).
//
//   series-parallel: G(k) holds the measured pose (paper) or the measured previous increment;
//                    loss = 1/(2T) sum_k |O(k) - O*(k)|^2 on the scaled outputs;
//   parallel:        from the first step on, the network's own outputs are fed back and the pose
//                    is composed from them; loss = 1/(2T) sum_k sum_c w_c (q_m - q)_c^2(k+1) on
//                    the raw poses [m^2, rad^2], plus an optional term on the scaled outputs.

#include <Eigen/Core>

#include "anpc/ident/data.hpp"
#include "anpc/ident/model.hpp"

namespace anpc::ident {

/// A data set in the arrays a model form reads.
struct PreparedSet {
  Eigen::MatrixXd torque;     ///< tau(k) [2 x T]
  Eigen::MatrixXd pose;       ///< measured q(k) [3 x (T+1)]
  Eigen::MatrixXd increment;  ///< measured o(k) of q(k) -> q(k+1), increment form [3 x T]
  Eigen::MatrixXd target;     ///< raw output target: o(k) or q(k+1) [3 x T]
  [[nodiscard]] Eigen::Index samples() const { return torque.cols(); }
};

[[nodiscard]] PreparedSet prepare(const IdentificationData& data, ModelForm form,
                                  IncrementCoordinates coordinates);

/// tau(k-1), ..., tau(k-H) of a set [2H], zero before its first sample.
[[nodiscard]] TorqueHistory previous_torques(const PreparedSet& set, Eigen::Index k,
                                             int torque_history);

/// Scaling from a training set: mean and standard deviation of each input and output; the
/// fed-back slots of G take the scaling of the outputs, every previous torque that of the torques.
[[nodiscard]] Scaling fit_scaling(const PreparedSet& set, ModelForm form, int torque_history = 1);

enum class Configuration { SeriesParallel, Parallel };

struct RolloutSettings {
  Eigen::Vector3d pose_weights = Eigen::Vector3d::Ones();  ///< w_c of the parallel loss
  double parallel_output_weight = 0.0;  ///< weight of the scaled-output term in parallel
};

/// Workspace for runs of up to `max_steps` samples. Allocation-free after construction.
class Rollout {
 public:
  Rollout(const IdentifierModel& model, Eigen::Index max_steps, RolloutSettings settings = {});

  /// Runs samples [begin, begin + steps) of `set` from the context `initial_context` [hidden].
  /// Returns the loss; when `gradient` is given it receives dloss/dparameters (overwritten).
  double run(const IdentifierModel& model, const PreparedSet& set, Eigen::Index begin,
             Eigen::Index steps, Configuration configuration,
             const Eigen::Ref<const Eigen::VectorXd>& initial_context,
             Eigen::VectorXd* gradient = nullptr);

  /// Series-parallel contexts ctx(0..T) over a whole set [hidden x (T+1)] (T <= max_steps).
  const Eigen::MatrixXd& series_parallel_contexts(const IdentifierModel& model,
                                                  const PreparedSet& set);

  /// Predicted poses q_m(begin+1 .. begin+steps) of the last run [3 x steps].
  [[nodiscard]] auto predicted_poses() const { return poses_.middleCols(1, steps_); }
  /// Scaled inputs G(k) and hidden outputs h(k) of the last run [inputs or hidden x steps].
  [[nodiscard]] auto scaled_inputs() const { return inputs_.leftCols(steps_); }
  [[nodiscard]] auto hidden_outputs() const { return hidden_.leftCols(steps_); }
  [[nodiscard]] Eigen::Index max_steps() const { return max_steps_; }
  [[nodiscard]] const RolloutSettings& settings() const { return settings_; }

 private:
  RolloutSettings settings_;
  Eigen::Index max_steps_;
  Eigen::Index steps_ = 0;
  Eigen::MatrixXd inputs_;    // scaled G(k) [inputs x max]
  Eigen::MatrixXd contexts_;  // ctx(k) [hidden x (max + 1)]
  Eigen::MatrixXd hidden_;    // h(k) [hidden x max]
  Eigen::MatrixXd outputs_;   // scaled O(k) [3 x max]
  Eigen::MatrixXd raw_;       // raw o(k) [3 x max]
  Eigen::MatrixXd poses_;     // q_m(k) [3 x (max + 1)]
  Eigen::MatrixXd all_contexts_;
  Eigen::VectorXd d_input_, d_context_, d_context_prev_, d_output_;
};

}  // namespace anpc::ident
