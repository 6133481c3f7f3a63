#include "anpc/control/baselines/linear_mpc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "anpc/plant/kinematics.hpp"

namespace anpc::control {

namespace {

void require_mpc(bool ok, const char* setting, const char* expected) {
  if (!ok)
    throw std::invalid_argument(std::string("LinearMpcSettings.") + setting + " " + expected);
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

std::string_view to_string(MpcModel m) {
  return m == MpcModel::Kinematic ? "kinematic" : "velocity-augmented";
}

std::optional<MpcModel> mpc_model_from_string(std::string_view s) {
  if (s == "kinematic") return MpcModel::Kinematic;
  if (s == "velocity-augmented") return MpcModel::VelocityAugmented;
  return std::nullopt;
}

LinearMpcSettings LinearMpcSettings::kinematic() {
  LinearMpcSettings s;
  s.model = MpcModel::Kinematic;
  s.pose_weight = {1.0, 1.0, 0.01};
  s.input_weight = {0.1, 0.1};
  return s;
}

namespace {
using MpcRow = LinearMpcSettings;
const std::array kMpcModels{to_string(MpcModel::Kinematic), to_string(MpcModel::VelocityAugmented)};
const std::array kLinearMpcOptions{
    options::choice<MpcRow>(
        "model", {}, "kinematic or velocity-augmented", kMpcModels,
        [](const MpcRow& s) { return to_string(s.model); },
        [](MpcRow& s, std::string_view n) {
          const MpcModel model = *mpc_model_from_string(n);
          // The kinematic model's own defaults (docs/baselines.md) replace the augmented one's.
          if (model != s.model && model == MpcModel::Kinematic) s = MpcRow::kinematic();
          s.model = model;
        }),
    options::integer<MpcRow>("horizon", {}, "prediction steps N", 1, 100,
                             [](MpcRow& s) -> int& { return s.horizon; }),
    options::numbers<MpcRow>("pose_weight", "Q on (e_x [m], e_y [m], e_theta [rad])", 3, 0.0,
                             kUnbounded, [](MpcRow& s) -> double* { return s.pose_weight.data(); }),
    options::numbers<MpcRow>("velocity_weight", "Q on (v_r - v [m/s], omega_r - omega [rad/s])", 2,
                             0.0, kUnbounded,
                             [](MpcRow& s) -> double* { return s.velocity_weight.data(); }),
    options::numbers<MpcRow>(
        "input_weight", "R on the two inputs, each > 0", 2, 0.0, kUnbounded,
        [](MpcRow& s) -> double* { return s.input_weight.data(); }, true),
    options::number<MpcRow>("velocity_loop_gain", {},
                            "torque stage of the kinematic model, in (0, 1]", 1e-6, 1.0,
                            [](MpcRow& s) -> double& { return s.velocity_loop_gain; }),
};
}  // namespace

std::span<const Option<LinearMpcSettings>> linear_mpc_options() { return kLinearMpcOptions; }

void LinearMpcSettings::validate() const {
  check_options(linear_mpc_options(), *this, "LinearMpcSettings");
  require_mpc(qp_max_iterations >= 1, "qp_max_iterations", "must be >= 1");
}

void discretise_zoh(const LinearMpc::StateMatrix& a_continuous,
                    const LinearMpc::InputMatrix& b_continuous, double ts_s,
                    LinearMpc::StateMatrix& a_discrete, LinearMpc::InputMatrix& b_discrete) {
  using M = LinearMpc::StateMatrix;
  // Halve the interval until ||A h|| <= 1/2, sum the series of Phi(h) = exp(A h) and
  // Psi(h) = int_0^h exp(A s) ds = h sum (A h)^k / (k + 1)!, then double back up with
  // Phi(2h) = Phi(h)^2 and Psi(2h) = (I + Phi(h)) Psi(h).
  const double norm = (a_continuous * ts_s).cwiseAbs().rowwise().sum().maxCoeff();
  int doublings = 0;
  if (norm > 0.5) doublings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const double h = std::ldexp(ts_s, -doublings);
  const M ah = a_continuous * h;
  M power = M::Identity();  // (A h)^k / k!
  M phi = M::Identity();
  M psi = M::Identity() * h;
  for (int k = 1; k <= 16; ++k) {  // 0.5^17 / 17! < 1e-19
    power = (power * ah) / static_cast<double>(k);
    phi += power;
    psi += power * (h / static_cast<double>(k + 1));
  }
  for (int i = 0; i < doublings; ++i) {
    psi = ((M::Identity() + phi) * psi).eval();
    phi = (phi * phi).eval();
  }
  a_discrete = phi;
  b_discrete = psi * b_continuous;
}

LinearMpc::LinearMpc(const ControlContext& context, Settings settings)
    : context_(context), settings_(std::move(settings)) {
  context_.validate();
  settings_.validate();
  state_ = std::make_unique<baselines::EstimatedState>(context_);
  const auto n = static_cast<std::size_t>(settings_.horizon);
  const Eigen::Index states = kStates * settings_.horizon;
  const Eigen::Index inputs = kInputs * settings_.horizon;
  a_.assign(n, StateMatrix::Zero());
  b_.assign(n, InputMatrix::Zero());
  tau_ref_.assign(n, Torques::Zero());
  z_free_ = Eigen::VectorXd::Zero(states);
  gamma_ = Eigen::MatrixXd::Zero(states, inputs);
  q_gamma_ = Eigen::MatrixXd::Zero(states, inputs);
  hessian_ = Eigen::MatrixXd::Zero(inputs, inputs);
  gradient_ = Eigen::VectorXd::Zero(inputs);
  inputs_ = Eigen::VectorXd::Zero(inputs);
  lower_ = Eigen::VectorXd::Constant(inputs, -kInf);
  upper_ = Eigen::VectorXd::Constant(inputs, kInf);
  qp_matrix_ = Eigen::MatrixXd::Zero(inputs, inputs);
  qp_rhs_ = Eigen::VectorXd::Zero(inputs);
  free_.assign(static_cast<std::size_t>(inputs), 0);
  bound_.assign(static_cast<std::size_t>(inputs), 0);
  cholesky_.compute(Eigen::MatrixXd::Identity(inputs, inputs));  // sizes its storage once
  q_diagonal_.head<3>() = settings_.pose_weight;
  if (settings_.model == MpcModel::VelocityAugmented) {
    q_diagonal_.tail<2>() = settings_.velocity_weight;
  }
}

void LinearMpc::reset(const Pose& initial_pose) {
  state_->reset(initial_pose);
  inputs_.setZero();
  lower_.setConstant(-kInf);
  upper_.setConstant(kInf);
}

std::span<const double> LinearMpc::last_inputs() const {
  return {inputs_.data(), static_cast<std::size_t>(inputs_.size())};
}
std::span<const double> LinearMpc::last_lower() const {
  return {lower_.data(), static_cast<std::size_t>(lower_.size())};
}
std::span<const double> LinearMpc::last_upper() const {
  return {upper_.data(), static_cast<std::size_t>(upper_.size())};
}

// The error model linearised about the reference of each predicted sample, discretised exactly.
void LinearMpc::discretise_horizon(std::span<const Pose> reference) {
  const double ts = context_.sample_time_s;
  const bool augmented = settings_.model == MpcModel::VelocityAugmented;
  const plant::Parameters& p = context_.nominal;
  for (int i = 0; i < settings_.horizon; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector2d mean = plant::arc_velocity(reference[k], reference[k + 1], ts);
    StateMatrix a = StateMatrix::Zero();
    InputMatrix b = InputMatrix::Zero();
    a(0, 1) = mean.y();   // e_x' = omega_r e_y + ...
    a(1, 0) = -mean.y();  // e_y' = -omega_r e_x + v_r e_theta
    a(1, 2) = mean.x();
    if (augmented) {
      a(0, 3) = 1.0;  // ... + eps_v
      a(2, 4) = 1.0;  // e_theta' = eps_omega
      // eps' = -(accelerations of tau'), columns (tau'_R, tau'_L).
      b(3, 0) = -p.linear_gain();
      b(3, 1) = -p.linear_gain();
      b(4, 0) = p.angular_gain();
      b(4, 1) = -p.angular_gain();
      tau_ref_[k] = plant::torques_for_accelerations(
          p, baselines::reference_motion(reference, i, ts).acceleration);
    } else {
      b(0, 0) = 1.0;  // u_1
      b(2, 1) = 1.0;  // u_2
    }
    discretise_zoh(a, b, ts, a_[k], b_[k]);
  }
}

// Z = z_free + Gamma U over the horizon; H = Gamma' Q Gamma + R, g = Gamma' Q z_free.
void LinearMpc::build_batch() {
  const int n = settings_.horizon;
  State z = z0_;
  for (int i = 0; i < n; ++i) {
    z = a_[static_cast<std::size_t>(i)] * z;
    z_free_.segment<kStates>(kStates * i) = z;
  }
  for (int j = 0; j < n; ++j) {
    InputMatrix block = b_[static_cast<std::size_t>(j)];  // effect of u_j on z_{j+1}
    for (int i = j; i < n; ++i) {
      if (i > j) block = a_[static_cast<std::size_t>(i)] * block;
      gamma_.block<kStates, kInputs>(kStates * i, kInputs * j) = block;
    }
  }
  for (int i = 0; i < n; ++i) {
    q_gamma_.middleRows<kStates>(kStates * i) =
        q_diagonal_.asDiagonal() * gamma_.middleRows<kStates>(kStates * i);
  }
  hessian_.noalias() = gamma_.transpose() * q_gamma_;
  for (int j = 0; j < n; ++j) {
    hessian_(kInputs * j, kInputs * j) += settings_.input_weight.x();
    hessian_(kInputs * j + 1, kInputs * j + 1) += settings_.input_weight.y();
  }
  gradient_.noalias() = q_gamma_.transpose() * z_free_;
}

// Solves K y = b in place for the leading n x n block of K (symmetric positive definite) by
// Cholesky; allocation-free. Returns false when K is not positive definite.
static bool solve_leading_block(Eigen::MatrixXd& k, Eigen::Index n, Eigen::VectorXd& b) {
  for (Eigen::Index j = 0; j < n; ++j) {  // K = L L', L in the lower triangle
    double d = k(j, j);
    for (Eigen::Index m = 0; m < j; ++m) d -= k(j, m) * k(j, m);
    if (!(d > 0.0)) return false;
    k(j, j) = std::sqrt(d);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = k(i, j);
      for (Eigen::Index m = 0; m < j; ++m) v -= k(i, m) * k(j, m);
      k(i, j) = v / k(j, j);
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {  // L z = b
    for (Eigen::Index m = 0; m < i; ++m) b(i) -= k(i, m) * b(m);
    b(i) /= k(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {  // L' y = z
    for (Eigen::Index m = i + 1; m < n; ++m) b(i) -= k(m, i) * b(m);
    b(i) /= k(i, i);
  }
  return true;
}

// min 1/2 U' H U + g' U on lower <= U <= upper by a primal active-set method, started from the
// clipped unconstrained minimiser in inputs_: minimise over the free variables with the others
// at their bounds, stop at the first bound in the way (and fix it), or, at the subspace
// minimiser, free the bound whose multiplier has the wrong sign. Finite for H > 0; returns the
// iterations used, or -1 at the iteration limit (inputs_ is feasible either way).
int LinearMpc::solve_box_qp() {
  const Eigen::Index n = inputs_.size();
  inputs_ = inputs_.cwiseMax(lower_).cwiseMin(upper_);
  for (Eigen::Index j = 0; j < n; ++j) {
    bound_[static_cast<std::size_t>(j)] =
        inputs_(j) <= lower_(j) ? -1 : (inputs_(j) >= upper_(j) ? 1 : 0);
  }
  const double tolerance = 1e-12 * (1.0 + gradient_.cwiseAbs().maxCoeff());
  for (int iteration = 1; iteration <= settings_.qp_max_iterations; ++iteration) {
    Eigen::Index free_count = 0;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (bound_[static_cast<std::size_t>(j)] == 0)
        free_[static_cast<std::size_t>(free_count++)] = j;
    }
    for (Eigen::Index a = 0; a < free_count; ++a) {
      const Eigen::Index i = free_[static_cast<std::size_t>(a)];
      double r = -gradient_(i);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (bound_[static_cast<std::size_t>(j)] != 0) r -= hessian_(i, j) * inputs_(j);
      }
      qp_rhs_(a) = r;
      for (Eigen::Index b = 0; b < free_count; ++b) {
        qp_matrix_(a, b) = hessian_(i, free_[static_cast<std::size_t>(b)]);
      }
    }
    if (!solve_leading_block(qp_matrix_, free_count, qp_rhs_)) return -1;
    // Move towards the subspace minimiser up to the first bound in the way.
    double step = 1.0;
    Eigen::Index blocking = -1;
    int blocking_side = 0;
    for (Eigen::Index a = 0; a < free_count; ++a) {
      const Eigen::Index i = free_[static_cast<std::size_t>(a)];
      const double d = qp_rhs_(a) - inputs_(i);
      if (d < 0.0 && qp_rhs_(a) < lower_(i) && (lower_(i) - inputs_(i)) / d < step) {
        step = (lower_(i) - inputs_(i)) / d;
        blocking = i;
        blocking_side = -1;
      } else if (d > 0.0 && qp_rhs_(a) > upper_(i) && (upper_(i) - inputs_(i)) / d < step) {
        step = (upper_(i) - inputs_(i)) / d;
        blocking = i;
        blocking_side = 1;
      }
    }
    step = std::max(step, 0.0);
    for (Eigen::Index a = 0; a < free_count; ++a) {
      const Eigen::Index i = free_[static_cast<std::size_t>(a)];
      inputs_(i) += step * (qp_rhs_(a) - inputs_(i));
    }
    if (blocking >= 0) {
      inputs_(blocking) = blocking_side < 0 ? lower_(blocking) : upper_(blocking);
      bound_[static_cast<std::size_t>(blocking)] = blocking_side;
      continue;
    }
    // At the subspace minimiser: a bound whose multiplier points inwards is released.
    double worst = tolerance;
    Eigen::Index release = -1;
    for (Eigen::Index j = 0; j < n; ++j) {
      const int side = bound_[static_cast<std::size_t>(j)];
      if (side == 0) continue;
      const double g = hessian_.col(j).dot(inputs_) + gradient_(j);  // H symmetric
      const double violation = side < 0 ? -g : g;
      if (violation > worst) {
        worst = violation;
        release = j;
      }
    }
    if (release < 0) return iteration;
    bound_[static_cast<std::size_t>(release)] = 0;
  }
  return -1;
}

double LinearMpc::evaluate_cost(std::span<const double> inputs) const {
  const int n = settings_.horizon;
  State z = z0_;
  double cost = 0.0;
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector2d u(inputs[2 * k], inputs[2 * k + 1]);
    cost += 0.5 * (u.x() * u.x() * settings_.input_weight.x() +
                   u.y() * u.y() * settings_.input_weight.y());
    z = a_[k] * z + b_[k] * u;
    cost += 0.5 * z.dot(q_diagonal_.asDiagonal() * z);
  }
  return cost;
}

Status LinearMpc::step(const ControlInput& input, ControlOutput& output) noexcept {
  return state_->estimate_then(input, output, [&](const Pose& pose, const Eigen::Vector2d& v) {
    return control(pose, v, input, output);
  });
}

Status LinearMpc::control(const Pose& pose, const Eigen::Vector2d& velocity,
                          const ControlInput& input, ControlOutput& output) noexcept {
  output = ControlOutput{};
  const auto window = static_cast<std::size_t>(settings_.horizon) + 2;
  if (!baselines::input_is_finite(pose, velocity, input.reference, window)) {
    output.status = Status::InvalidInput;
    return output.status;
  }
  const double ts = context_.sample_time_s;
  const bool augmented = settings_.model == MpcModel::VelocityAugmented;
  const Pose e = pose_error_robot_frame(input.reference[0], pose);
  const baselines::ReferenceMotion now = baselines::reference_motion(input.reference, 0, ts);

  z0_.setZero();
  z0_.head<3>() = e;
  if (augmented) z0_.tail<2>() = now.velocity - velocity;
  discretise_horizon(input.reference);
  build_batch();

  cholesky_.compute(hessian_);
  inputs_ = -gradient_;
  cholesky_.solveInPlace(inputs_);

  Status status = Status::Ok;
  if (augmented && context_.limits.active()) {
    const Eigen::Vector2d limit(context_.limits.max_abs_right_Nm, context_.limits.max_abs_left_Nm);
    for (int i = 0; i < settings_.horizon; ++i) {
      const Torques& ref = tau_ref_[static_cast<std::size_t>(i)];
      lower_.segment<2>(2 * i) = -limit - ref;
      upper_.segment<2>(2 * i) = limit - ref;
    }
    const bool inside =
        (inputs_.array() >= lower_.array()).all() && (inputs_.array() <= upper_.array()).all();
    if (!inside) {
      const int iterations = solve_box_qp();  // -1 at the limit
      output.iterations = iterations < 0 ? settings_.qp_max_iterations : iterations;
      if (iterations < 0) status = Status::MaxIterations;
    }
  }

  const Eigen::Vector2d first = inputs_.head<2>();
  if (augmented) {
    output.tau_ref = tau_ref_[0];
    output.tau = context_.limits.clamp(tau_ref_[0] + first);  // the clamp only removes rounding
  } else {
    // u = (v_r cos(e_theta) - v_c, omega_r - omega_c): the commanded velocities.
    const Eigen::Vector2d command = baselines::clamp_velocity(
        {now.velocity.x() * std::cos(e.z()) - first.x(), now.velocity.y() - first.y()},
        context_.motion);
    const baselines::TorqueStageResult t = baselines::velocity_torque_stage(
        context_.nominal, context_.limits, ts, settings_.velocity_loop_gain, command, velocity,
        now.acceleration);
    output.tau = t.tau;
    output.tau_ref = t.tau_ref;
  }
  const Torques planned = output.tau;
  output.tau =
      limit_motion(context_.motion, context_.nominal, ts, velocity, planned, context_.limits);
  output.motion_limited = output.tau != planned;
  output.tau_feedback = output.tau - output.tau_ref;
  output.cost = evaluate_cost(last_inputs());
  output.status = status;
  if (!output.tau.allFinite() || !std::isfinite(output.cost)) {
    output = ControlOutput{};
    output.status = Status::NonFinite;
    inputs_.setZero();
  }
  return output.status;
}

}  // namespace anpc::control
