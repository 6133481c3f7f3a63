#include "anpc/ident/sensitivity.hpp"

#include <cmath>

#include "anpc/ident/identifier.hpp"

namespace anpc::ident {

namespace {

// One step of the identifier from z with its sensitivities: z_next = F(z, tau; w) and
// S_next = dF/dz S + dF/dw. Reuses its buffers.
class SensitivityStep {
 public:
  explicit SensitivityStep(const IdentifierModel& model)
      : id_(model), net_(id_.model().network), n_(id_.state_size()), p_(net_.parameter_count()) {
    a_ = Eigen::MatrixXd::Zero(n_, n_);
    b_ = Eigen::MatrixXd::Zero(n_, p_);
    d_output_ = Eigen::MatrixXd::Zero(kOutputs, p_);
    raw_ = Eigen::VectorXd::Zero(net_.inputs());
    input_ = raw_;
    hidden_ = Eigen::VectorXd::Zero(net_.hidden());
    output_ = Eigen::VectorXd::Zero(kOutputs);
    unit_out_ = output_;
    unit_ctx_ = hidden_;
    d_in_ = raw_;
    d_ctx_ = hidden_;
    row_ = Eigen::VectorXd::Zero(p_);
  }

  [[nodiscard]] int state_size() const { return n_; }
  [[nodiscard]] const PostureIdentifier& identifier() const { return id_; }

  /// Also leaves do(k)/dw (raw output, total) in `d_output_total`.
  void operator()(const Eigen::VectorXd& z, const Torques& tau, const Eigen::MatrixXd& s,
                  Eigen::VectorXd& z_next, Eigen::MatrixXd& s_next, Eigen::MatrixXd& d_output_total,
                  bool with_sensitivity) {
    if (!with_sensitivity) {
      id_.step(z, tau, z_next, nullptr, nullptr);
      return;
    }
    const IdentifierModel& m = id_.model();
    const Scaling& sc = m.scaling;
    const bool increment = m.form == ModelForm::Increment;
    const Eigen::Index co = id_.context_offset(), nh = net_.hidden();
    id_.step(z, tau, z_next, &a_, nullptr);
    // The step's own dependence on the weights: unit vector-Jacobian products.
    const Eigen::Vector3d o_prev =
        increment ? Eigen::Vector3d(z.segment<3>(3)) : Eigen::Vector3d::Zero();
    const Torques tau_prev = increment ? Torques(z.segment<2>(6)) : Torques::Zero();
    raw_input(m.form, tau, z.head<3>(), o_prev, tau_prev, raw_);
    input_ = (raw_ - sc.input_offset).cwiseQuotient(sc.input_scale);
    const Eigen::VectorXd context = z.segment(co, nh);
    net_.forward_step(input_, context, hidden_, output_);
    b_.setZero();
    for (Eigen::Index i = 0; i < kOutputs; ++i) {
      unit_out_.setZero();
      unit_out_[i] = sc.output_scale[i];  // raw o = scale * O + offset
      unit_ctx_.setZero();
      row_.setZero();
      net_.backward_step(input_, context, hidden_, unit_out_, unit_ctx_, d_in_, d_ctx_, row_);
      d_output_.row(i) = row_.transpose();
    }
    for (Eigen::Index j = 0; j < nh; ++j) {
      unit_out_.setZero();
      unit_ctx_.setZero();
      unit_ctx_[j] = 1.0;
      row_.setZero();
      net_.backward_step(input_, context, hidden_, unit_out_, unit_ctx_, d_in_, d_ctx_, row_);
      b_.row(co + j) = row_.transpose();
    }
    const Eigen::Vector3d o = output_.cwiseProduct(sc.output_scale) + sc.output_offset;
    Eigen::Matrix3d d_next_d_pose, d_next_d_output;
    (void)next_pose(m.form, m.coordinates, z.head<3>(), o, &d_next_d_pose, &d_next_d_output);
    b_.topRows<3>() = d_next_d_output * d_output_;
    if (increment) b_.middleRows<3>(3) = d_output_;
    s_next.noalias() = a_ * s;
    s_next += b_;
    // do/dw total: the rows of o in z_next (increment) or the pose rows (paper: q_m = o).
    d_output_total = s_next.middleRows<3>(increment ? 3 : 0);
  }

 private:
  PostureIdentifier id_;
  const nn::ElmanNetwork& net_;
  int n_;
  Eigen::Index p_;
  Eigen::MatrixXd a_, b_, d_output_;
  Eigen::VectorXd raw_, input_, hidden_, output_, unit_out_, unit_ctx_, d_in_, d_ctx_, row_;
};

// The measured state (pose, last increment and torques) with the given context.
void measured_state(const PostureIdentifier& id, const PreparedSet& set, Eigen::Index k,
                    Eigen::VectorXd& z) {
  z.head<3>() = set.pose.col(k);
  if (id.model().form == ModelForm::Increment) {
    z.segment<3>(3) = k > 0 ? Eigen::Vector3d(set.increment.col(k - 1)) : Eigen::Vector3d::Zero();
    z.segment<2>(6) = k > 0 ? Torques(set.torque.col(k - 1)) : Torques::Zero();
  }
}

}  // namespace

void residuals(const IdentifierModel& model, const PreparedSet& set, Configuration configuration,
               Eigen::Index window, const Eigen::Vector3d& pose_weights, Eigen::VectorXd& r,
               Eigen::MatrixXd* jacobian) {
  SensitivityStep step(model);
  const Eigen::Index n = set.samples(), np = model.network.parameter_count();
  const int ns = step.state_size();
  const Eigen::Index co = step.identifier().context_offset();
  const double norm = 1.0 / std::sqrt(static_cast<double>(n));
  r.resize(3 * n);
  if (jacobian) jacobian->resize(3 * n, np);
  Eigen::VectorXd z = Eigen::VectorXd::Zero(ns), z_next = z;
  Eigen::MatrixXd s = Eigen::MatrixXd::Zero(ns, np), s_next = s, d_output(3, np);
  const Scaling& sc = model.scaling;

  if (configuration == Configuration::SeriesParallel) {
    for (Eigen::Index k = 0; k < n; ++k) {
      measured_state(step.identifier(), set, k, z);
      s.topRows(co).setZero();
      step(z, set.torque.col(k), s, z_next, s_next, d_output, jacobian != nullptr);
      const Eigen::Vector3d o = z_next.segment<3>(model.form == ModelForm::Increment ? 3 : 0);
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
  Eigen::MatrixXd start_context(model.network.hidden(), windows);
  std::vector<Eigen::MatrixXd> start_sensitivity(static_cast<std::size_t>(windows));
  for (Eigen::Index k = 0; k < n; ++k) {
    if (k % window == 0) {
      start_context.col(k / window) = z.segment(co, model.network.hidden());
      start_sensitivity[static_cast<std::size_t>(k / window)] = s.bottomRows(ns - co);
    }
    measured_state(step.identifier(), set, k, z);
    s.topRows(co).setZero();
    step(z, set.torque.col(k), s, z_next, s_next, d_output, jacobian != nullptr);
    z.swap(z_next);
    s.swap(s_next);
  }
  const Eigen::Vector3d root_weights = pose_weights.cwiseSqrt();
  for (Eigen::Index w = 0; w < windows; ++w) {
    const Eigen::Index begin = w * window, end = std::min(n, begin + window);
    measured_state(step.identifier(), set, begin, z);
    z.segment(co, model.network.hidden()) = start_context.col(w);
    s.topRows(co).setZero();
    s.bottomRows(ns - co) = start_sensitivity[static_cast<std::size_t>(w)];
    for (Eigen::Index k = begin; k < end; ++k) {
      step(z, set.torque.col(k), s, z_next, s_next, d_output, jacobian != nullptr);
      r.segment<3>(3 * k) =
          norm * root_weights.cwiseProduct(z_next.head<3>() - set.pose.col(k + 1));
      if (jacobian) {
        jacobian->middleRows<3>(3 * k) = norm * root_weights.asDiagonal() * s_next.topRows<3>();
      }
      z.swap(z_next);
      s.swap(s_next);
    }
  }
}

}  // namespace anpc::ident
