#include "anpc/ident/sensitivity.hpp"

#include <cmath>

#include "anpc/ident/step.hpp"

namespace anpc::ident {

namespace {

// One step of the identifier from z with its sensitivities: z_next = F(z, tau) and
// S_next = dF/dz S + dF/dw. Reuses its buffers.
class SensitivityStep {
 public:
  explicit SensitivityStep(const IdentifierModel& model)
      : step_(model), n_(step_.layout().size), p_(model.network.parameter_count()) {
    a_ = Eigen::MatrixXd::Zero(n_, n_);
    b_ = Eigen::MatrixXd::Zero(n_, p_);
  }

  [[nodiscard]] const StateLayout& layout() const { return step_.layout(); }

  /// Also leaves do(k)/dw (raw output, total) in `d_output_total`.
  void operator()(const Eigen::VectorXd& z, const Torques& tau, const Eigen::MatrixXd& s,
                  Eigen::VectorXd& z_next, Eigen::MatrixXd& s_next, Eigen::MatrixXd& d_output_total,
                  bool with_sensitivity) {
    if (!with_sensitivity) {
      step_.step(z, tau, z_next);
      return;
    }
    step_.step(z, tau, z_next, {&a_, nullptr, &b_});
    s_next.noalias() = a_ * s;
    s_next += b_;
    // do/dw total: the rows of o in z_next (increment) or the pose rows (paper: q_m = o).
    d_output_total =
        s_next.middleRows<3>(layout().has_increment() ? layout().increment : StateLayout::kPose);
  }

 private:
  IdentifierStep step_;
  Eigen::Index n_, p_;
  Eigen::MatrixXd a_, b_;
};

// The measured state (pose, last increment and torques) with the given context.
void measured_state(const StateLayout& layout, const PreparedSet& set, Eigen::Index k,
                    Eigen::VectorXd& z) {
  z.segment<3>(StateLayout::kPose) = set.pose.col(k);
  if (layout.has_increment()) {
    z.segment<3>(layout.increment) =
        k > 0 ? Eigen::Vector3d(set.increment.col(k - 1)) : Eigen::Vector3d::Zero();
    z.segment(layout.previous_torque, 2 * layout.torque_history) =
        previous_torques(set, k, static_cast<int>(layout.torque_history));
  }
}

}  // namespace

void residuals(const IdentifierModel& model, const PreparedSet& set, Configuration configuration,
               Eigen::Index window, const Eigen::Vector3d& pose_weights, Eigen::VectorXd& r,
               Eigen::MatrixXd* jacobian) {
  SensitivityStep step(model);
  const Eigen::Index n = set.samples(), np = model.network.parameter_count();
  const StateLayout& layout = step.layout();
  const Eigen::Index ns = layout.size, co = layout.context, nh = layout.hidden;
  const double norm = 1.0 / std::sqrt(static_cast<double>(n));
  r.resize(3 * n);
  if (jacobian) jacobian->resize(3 * n, np);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(ns), z_next = z;
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(ns, np), s_next = s, d_output(3, np);
  const Scaling& sc = model.scaling;

  if (configuration == Configuration::SeriesParallel) {
    for (Eigen::Index k = 0; k < n; ++k) {
      measured_state(layout, set, k, z);
      s.topRows(co).setZero();
      step(z, set.torque.col(k), s, z_next, s_next, d_output, jacobian != nullptr);
      const Eigen::Vector3d o =
          z_next.segment<3>(layout.has_increment() ? layout.increment : StateLayout::kPose);
      r.segment<3>(3 * k) = norm * (o - set.target.col(k)).cwiseQuotient(sc.output_scale);
      if (jacobian) {
        jacobian->middleRows<3>(3 * k) =
            norm * sc.output_scale.cwiseInverse().asDiagonal() * d_output;
      }
      z.swap(z_next);
      s.swap(s_next);
    }
    return;
  }
  // Series-parallel contexts (and their sensitivities) at the start of every window.
  const Eigen::Index windows = (n + window - 1) / window;
  Eigen::MatrixXd start_context(nh, windows);
  std::vector<Eigen::MatrixXd> start_sensitivity(static_cast<std::size_t>(windows));
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k % window == 0) {
      start_context.col(k / window) = z.segment(co, nh);
      start_sensitivity[static_cast<std::size_t>(k / window)] = s.bottomRows(ns - co);
    }
    measured_state(layout, set, k, z);
    s.topRows(co).setZero();
    step(z, set.torque.col(k), s, z_next, s_next, d_output, jacobian != nullptr);
    z.swap(z_next);
    s.swap(s_next);
  }
  const Eigen::Vector3d root_weights = pose_weights.cwiseSqrt();
  for (Eigen::Index w = 0; w < windows; ++w) {
    const Eigen::Index begin = w * window, end = std::min(n, begin + window);
    measured_state(layout, set, begin, z);
    z.segment(co, nh) = start_context.col(w);
    s.topRows(co).setZero();
    s.bottomRows(ns - co) = start_sensitivity[static_cast<std::size_t>(w)];
    for (Eigen::Index k = begin; k < end; ++k) {
      step(z, set.torque.col(k), s, z_next, s_next, d_output, jacobian != nullptr);
      r.segment<3>(3 * k) = norm * root_weights.cwiseProduct(z_next.segment<3>(StateLayout::kPose) -
                                                             set.pose.col(k + 1));
      if (jacobian) {
        jacobian->middleRows<3>(3 * k) =
            norm * root_weights.asDiagonal() * s_next.middleRows<3>(StateLayout::kPose);
      }
      z.swap(z_next);
      s.swap(s_next);
    }
  }
}

}  // namespace anpc::ident
