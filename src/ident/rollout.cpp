#include "anpc/ident/rollout.hpp"

#include <cmath>
#include <stdexcept>

#include "anpc/ident/step.hpp"

namespace anpc::ident {

PreparedSet prepare(const IdentificationData& data, ModelForm form,
                    IncrementCoordinates coordinates) {
  const Eigen::Index n = data.samples();
  PreparedSet s;
  s.torque.resize(2, n);
  s.pose.resize(3, n + 1);
  s.increment.resize(3, n);
  s.target.resize(3, n);
  for (Eigen::Index k = 0; k <= n; ++k) s.pose.col(k) = data.measured[static_cast<std::size_t>(k)];
  for (Eigen::Index k = 0; k < n; ++k) {
    s.torque.col(k) = data.torque[static_cast<std::size_t>(k)];
    s.increment.col(k) = encode_increment(coordinates, s.pose.col(k), s.pose.col(k + 1));
    s.target.col(k) = output_target(form, coordinates, s.pose.col(k), s.pose.col(k + 1));
  }
  return s;
}

TorqueHistory previous_torques(const PreparedSet& set, Eigen::Index k, int torque_history) {
  TorqueHistory taus = TorqueHistory::Zero(2 * torque_history);
  for (Eigen::Index h = 1; h <= torque_history && h <= k; ++h) {
    taus.segment<2>(2 * (h - 1)) = set.torque.col(k - h);
  }
  return taus;
}

namespace {
void mean_and_scale(const Eigen::Ref<const Eigen::MatrixXd>& m, Eigen::Ref<Eigen::VectorXd> mean,
                    Eigen::Ref<Eigen::VectorXd> scale) {
  const auto n = static_cast<double>(m.cols());
  mean = m.rowwise().mean();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    const double sd = std::sqrt((m.row(r).array() - mean[r]).square().sum() / n);
    scale[r] = sd > 1e-12 ? sd : 1.0;
  }
}
}  // namespace

Scaling fit_scaling(const PreparedSet& set, ModelForm form, int torque_history) {
  Scaling s = Scaling::identity(form, torque_history);
  Eigen::VectorXd torque_mean(2), torque_scale(2);
  mean_and_scale(set.torque, torque_mean, torque_scale);
  mean_and_scale(set.target, s.output_offset, s.output_scale);
  s.input_offset.head<2>() = torque_mean;
  s.input_scale.head<2>() = torque_scale;
  s.input_offset.segment<3>(kFedBackInput) = s.output_offset;
  s.input_scale.segment<3>(kFedBackInput) = s.output_scale;
  if (form == ModelForm::Increment) {
    for (int h = 0; h < torque_history; ++h) {
      s.input_offset.segment<2>(kPreviousTorqueInput + 2 * h) = torque_mean;
      s.input_scale.segment<2>(kPreviousTorqueInput + 2 * h) = torque_scale;
    }
  }
  return s;
}

Rollout::Rollout(const IdentifierModel& model, Eigen::Index max_steps, RolloutSettings settings)
    : settings_(settings), max_steps_(max_steps) {
  if (max_steps < 1) throw std::invalid_argument("Rollout: max_steps must be >= 1");
  const Eigen::Index ni = model.network.inputs(), nh = model.network.hidden();
  inputs_ = Eigen::MatrixXd::Zero(ni, max_steps);
  contexts_ = Eigen::MatrixXd::Zero(nh, max_steps + 1);
  hidden_ = Eigen::MatrixXd::Zero(nh, max_steps);
  outputs_ = Eigen::MatrixXd::Zero(kOutputs, max_steps);
  raw_ = Eigen::MatrixXd::Zero(kOutputs, max_steps);
  poses_ = Eigen::MatrixXd::Zero(3, max_steps + 1);
  all_contexts_ = Eigen::MatrixXd::Zero(nh, max_steps + 1);
  d_input_ = Eigen::VectorXd::Zero(ni);
  d_context_ = Eigen::VectorXd::Zero(nh);
  d_context_prev_ = Eigen::VectorXd::Zero(nh);
  d_output_ = Eigen::VectorXd::Zero(kOutputs);
}

const Eigen::MatrixXd& Rollout::series_parallel_contexts(const IdentifierModel& model,
                                                         const PreparedSet& set) {
  const Eigen::Index n = set.samples();
  if (n > max_steps_) throw std::invalid_argument("Rollout: set longer than max_steps");
  all_contexts_.col(0).setZero();
  run(model, set, 0, n, Configuration::SeriesParallel, all_contexts_.col(0));
  all_contexts_.leftCols(n + 1) = contexts_.leftCols(n + 1);
  return all_contexts_;
}

double Rollout::run(const IdentifierModel& model, const PreparedSet& set, Eigen::Index begin,
                    Eigen::Index steps, Configuration configuration,
                    const Eigen::Ref<const Eigen::VectorXd>& initial_context,
                    Eigen::VectorXd* gradient) {
  if (steps < 1 || steps > max_steps_ || begin < 0 || begin + steps > set.samples()) {
    throw std::invalid_argument("Rollout::run: window outside the set or the workspace");
  }
  const nn::ElmanNetwork& net = model.network;
  const Scaling& sc = model.scaling;
  const ModelForm form = model.form;
  const bool parallel = configuration == Configuration::Parallel;
  steps_ = steps;

  // ---- Forward ------------------------------------------------------------------------------
  contexts_.col(0) = initial_context;
  poses_.col(0) = set.pose.col(begin);
  double loss = 0.0;
  for (Eigen::Index i = 0; i < steps; ++i) {
    const Eigen::Index k = begin + i;
    const Torques tau = set.torque.col(k);
    const TorqueHistory tau_prev = previous_torques(set, k, model.torque_history);
    Eigen::Vector3d o_prev = Eigen::Vector3d::Zero();
    if (parallel && i > 0) {
      o_prev = raw_.col(i - 1);
    } else if (k > 0) {
      o_prev = set.increment.col(k - 1);
    }
    const Pose pose = parallel ? Pose(poses_.col(i)) : Pose(set.pose.col(k));
    poses_.col(i + 1) = step_forward(
        model, {pose, o_prev, tau_prev}, tau, contexts_.col(i),
        {inputs_.col(i), hidden_.col(i), outputs_.col(i), raw_.col(i), contexts_.col(i + 1)});
    const Eigen::Vector3d target_scaled =
        (set.target.col(k) - sc.output_offset).cwiseQuotient(sc.output_scale);
    const double output_error = (outputs_.col(i) - target_scaled).squaredNorm();
    if (parallel) {
      const Eigen::Vector3d e = poses_.col(i + 1) - set.pose.col(k + 1);
      loss += e.cwiseProduct(e).dot(settings_.pose_weights) +
              settings_.parallel_output_weight * output_error;
    } else {
      loss += output_error;
    }
  }
  const double norm = 0.5 / static_cast<double>(steps);
  loss *= norm;
  if (!gradient) return loss;

  // ---- Backward -----------------------------------------------------------------------------
  gradient->setZero(net.parameter_count());
  d_context_.setZero();                                  // dL/dctx(i+1)
  Eigen::Vector3d d_pose = Eigen::Vector3d::Zero();      // dL/dq_m(i+1) from later steps
  Eigen::Vector3d d_fed_back = Eigen::Vector3d::Zero();  // dL/do(i) through G(i+1), raw
  Eigen::Matrix3d d_next_d_pose, d_next_d_output;
  for (Eigen::Index i = steps - 1; i >= 0; --i) {
    const Eigen::Index k = begin + i;
    const Eigen::Vector3d target_scaled =
        (set.target.col(k) - sc.output_offset).cwiseQuotient(sc.output_scale);
    const Eigen::Vector3d d_output_term = 2.0 * norm * (outputs_.col(i) - target_scaled);
    if (parallel) {
      const Pose pose = poses_.col(i);
      (void)next_pose(form, model.coordinates, pose, raw_.col(i), &d_next_d_pose, &d_next_d_output);
      const Eigen::Vector3d e = poses_.col(i + 1) - set.pose.col(k + 1);
      const Eigen::Vector3d d_next = d_pose + 2.0 * norm * settings_.pose_weights.cwiseProduct(e);
      const Eigen::Vector3d d_raw = d_next_d_output.transpose() * d_next + d_fed_back;
      d_output_ =
          d_raw.cwiseProduct(sc.output_scale) + settings_.parallel_output_weight * d_output_term;
      net.backward_step(inputs_.col(i), contexts_.col(i), hidden_.col(i), d_output_, d_context_,
                        d_input_, d_context_prev_, *gradient);
      const Eigen::Vector3d d_fed_input =
          d_input_.segment<3>(kFedBackInput)
              .cwiseQuotient(sc.input_scale.segment<3>(kFedBackInput));
      if (form == ModelForm::Paper) {
        d_pose = d_fed_input;  // q_m(i) entered G(i)
        d_fed_back.setZero();
      } else {
        d_pose = d_next_d_pose.transpose() * d_next;
        d_fed_back = d_fed_input;  // o(i-1) entered G(i)
      }
    } else {
      d_output_ = d_output_term;
      net.backward_step(inputs_.col(i), contexts_.col(i), hidden_.col(i), d_output_, d_context_,
                        d_input_, d_context_prev_, *gradient);
    }
    d_context_.swap(d_context_prev_);
  }
  return loss;
}

}  // namespace anpc::ident
