#include "anpc/ident/model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "anpc/plant/kinematics.hpp"

namespace anpc::ident {

namespace {

// The rotation R(phi) of the plane through its cosine and sine, computed once per composition
// (a step and its Jacobians use R(phi) up to five times).
struct Rotation {
  explicit Rotation(double phi) : c(std::cos(phi)), s(std::sin(phi)) {}
  /// R(phi) (a, b).
  [[nodiscard]] Eigen::Vector2d apply(double a, double b) const {
    return {c * a - s * b, s * a + c * b};
  }
  /// dR(phi)/dphi (a, b).
  [[nodiscard]] Eigen::Vector2d derivative(double a, double b) const {
    return {-s * a - c * b, c * a - s * b};
  }
  double c, s;
};

}  // namespace

std::string_view to_string(ModelForm form) {
  return form == ModelForm::Paper ? "paper" : "increment";
}
std::string_view to_string(IncrementCoordinates coordinates) {
  return coordinates == IncrementCoordinates::Arc ? "arc" : "robot_frame";
}
std::optional<ModelForm> model_form_from_string(std::string_view s) {
  if (s == "paper") return ModelForm::Paper;
  if (s == "increment") return ModelForm::Increment;
  return std::nullopt;
}
std::optional<IncrementCoordinates> increment_coordinates_from_string(std::string_view s) {
  if (s == "arc") return IncrementCoordinates::Arc;
  if (s == "robot_frame") return IncrementCoordinates::RobotFrame;
  return std::nullopt;
}

Eigen::Index input_count(ModelForm form, int torque_history) {
  return form == ModelForm::Paper ? 5 : kPreviousTorqueInput + 2 * Eigen::Index{torque_history};
}

Scaling Scaling::identity(ModelForm form, int torque_history) {
  const Eigen::Index n = input_count(form, torque_history);
  return {Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n), Eigen::VectorXd::Zero(kOutputs),
          Eigen::VectorXd::Ones(kOutputs)};
}

IdentifierModel IdentifierModel::untrained(ModelForm form, IncrementCoordinates coordinates,
                                           Eigen::Index hidden, bool direct, double sample_time_s,
                                           std::uint64_t seed, int torque_history) {
  nn::ElmanTopology topology;
  topology.inputs = input_count(form, torque_history);
  topology.hidden = hidden;
  topology.outputs = kOutputs;
  topology.direct_input_output = direct;
  IdentifierModel m;
  m.form = form;
  m.coordinates = coordinates;
  m.sample_time_s = sample_time_s;
  m.torque_history = torque_history;
  m.network = nn::ElmanNetwork(topology, seed);
  m.scaling = Scaling::identity(form, torque_history);
  return m;
}

void IdentifierModel::validate() const {
  const auto fail = [](const std::string& what) {
    throw std::invalid_argument("identifier model: " + what);
  };
  if (!(std::isfinite(sample_time_s) && sample_time_s > 0.0)) fail("sample_time_s must be > 0");
  if (torque_history < 1 || torque_history > kMaxTorqueHistory) {
    fail("torque_history must be in [1, " + std::to_string(kMaxTorqueHistory) + "]");
  }
  const Eigen::Index n = inputs();
  if (network.inputs() != n) {
    fail("the " + std::string(to_string(form)) + " form needs " + std::to_string(n) +
         " network inputs, got " + std::to_string(network.inputs()));
  }
  if (network.outputs() != kOutputs) fail("the network must have 3 outputs");
  if (scaling.input_offset.size() != n || scaling.input_scale.size() != n ||
      scaling.output_offset.size() != kOutputs || scaling.output_scale.size() != kOutputs) {
    fail("scaling sizes do not match the network");
  }
  if (!scaling.input_offset.allFinite() || !scaling.output_offset.allFinite() ||
      !scaling.input_scale.allFinite() || !scaling.output_scale.allFinite() ||
      (scaling.input_scale.array() <= 0.0).any() || (scaling.output_scale.array() <= 0.0).any()) {
    fail("scaling must be finite with positive scales");
  }
  if (!network.parameters().allFinite()) fail("weights must be finite");
}

void raw_input(ModelForm form, const Torques& tau, const Pose& pose,
               const Eigen::Vector3d& previous_increment,
               const Eigen::Ref<const Eigen::VectorXd>& previous_taus,
               Eigen::Ref<Eigen::VectorXd> g) {
  g.head<2>() = tau;
  if (form == ModelForm::Paper) {
    g.segment<3>(kFedBackInput) = pose;
  } else {
    g.segment<3>(kFedBackInput) = previous_increment;
    g.segment(kPreviousTorqueInput, previous_taus.size()) = previous_taus;
  }
}

Eigen::Vector3d encode_increment(IncrementCoordinates coordinates, const Pose& pose,
                                 const Pose& next) {
  if (coordinates == IncrementCoordinates::Arc) return plant::arc_increment(pose, next);
  const double dtheta = wrap_angle(next.z() - pose.z());
  const double dx = next.x() - pose.x(), dy = next.y() - pose.y();
  const double c = std::cos(pose.z()), s = std::sin(pose.z());
  return {c * dx + s * dy, -s * dx + c * dy, dtheta};
}

Eigen::Vector3d output_target(ModelForm form, IncrementCoordinates coordinates, const Pose& pose,
                              const Pose& next) {
  if (form == ModelForm::Paper) return next;
  return encode_increment(coordinates, pose, next);
}

Pose next_pose(ModelForm form, IncrementCoordinates coordinates, const Pose& pose,
               const Eigen::Vector3d& o, Eigen::Matrix3d* d_next_d_pose,
               Eigen::Matrix3d* d_next_d_output) noexcept {
  if (form == ModelForm::Paper) {
    if (d_next_d_pose) d_next_d_pose->setZero();
    if (d_next_d_output) d_next_d_output->setIdentity();
    return o;
  }
  const double theta = pose.z();
  if (coordinates == IncrementCoordinates::RobotFrame) {
    const Rotation r(theta);
    const Eigen::Vector2d dp = r.apply(o.x(), o.y());
    if (d_next_d_pose) {
      d_next_d_pose->setIdentity();
      d_next_d_pose->block<2, 1>(0, 2) = r.derivative(o.x(), o.y());
    }
    if (d_next_d_output) {
      d_next_d_output->setZero();
      d_next_d_output->block<2, 1>(0, 0) << r.c, r.s;
      d_next_d_output->block<2, 1>(0, 1) << -r.s, r.c;
      (*d_next_d_output)(2, 2) = 1.0;
    }
    return {pose.x() + dp.x(), pose.y() + dp.y(), theta + o.z()};
  }
  // Arc: the chord (u, w) in the frame at mid-sample, u = arc length * sinc(dtheta / 2).
  const double half = 0.5 * o.z();
  const Rotation r(theta + half);
  const double c = plant::chord_per_arc(half);
  const double u = o.x() * c;
  const Eigen::Vector2d dp = r.apply(u, o.y());
  if (d_next_d_pose || d_next_d_output) {
    const Eigen::Vector2d d_phi = r.derivative(u, o.y());
    if (d_next_d_pose) {
      d_next_d_pose->setIdentity();
      d_next_d_pose->block<2, 1>(0, 2) = d_phi;
    }
    if (d_next_d_output) {
      d_next_d_output->setZero();
      d_next_d_output->block<2, 1>(0, 0) = r.apply(c, 0.0);
      d_next_d_output->block<2, 1>(0, 1) << -r.s, r.c;
      d_next_d_output->block<2, 1>(0, 2) =
          0.5 * d_phi + r.apply(0.5 * o.x() * plant::chord_per_arc_derivative(half), 0.0);
      (*d_next_d_output)(2, 2) = 1.0;
    }
  }
  return {pose.x() + dp.x(), pose.y() + dp.y(), theta + o.z()};
}

}  // namespace anpc::ident
