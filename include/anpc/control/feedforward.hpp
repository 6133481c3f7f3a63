#pragma once
// The steady-state part of the control, tau_ref (section III.B): the torques that keep the robot
// on the reference once it is there. The neural feedforward controller (an MLP trained through
// the identifier) is one; the inverse of the nominal model is another, for the nominal MPC and
// for comparison.

#include <span>

#include "anpc/control/controller.hpp"
#include "anpc/plant/robot.hpp"

namespace anpc::control {

class Feedforward {
 public:
  virtual ~Feedforward() = default;
  virtual void reset(const Pose& initial) = 0;
  /// tau_ref for the samples k .. k + out.size() - 1, from the reference window
  /// (input.reference[i] = q_r(t + i Ts), which holds at least out.size() + 2 poses), the
  /// measured pose and the last torques. Allocation-free, exception-free.
  virtual void reference_torques(const ControlInput& input, std::span<Torques> out) noexcept = 0;
  /// Online adaptation after a sample, given the pose that sample reached. Default: none.
  virtual void adapt(const ControlInput& /*input*/, const Torques& /*applied*/) noexcept {}
  [[nodiscard]] virtual std::string_view name() const = 0;
};

/// tau_ref = 0: all of the control comes from the feedback.
class ZeroFeedforward final : public Feedforward {
 public:
  void reset(const Pose&) override {}
  void reference_torques(const ControlInput&, std::span<Torques> out) noexcept override {
    for (auto& t : out) t.setZero();
  }
  [[nodiscard]] std::string_view name() const override { return "none"; }
};

/// The nominal model's inverse along the reference: the wheel torques whose accelerations are
/// the reference's linear and angular accelerations (by finite differences of the window).
class ModelInverseFeedforward final : public Feedforward {
 public:
  ModelInverseFeedforward(plant::Parameters parameters, double sample_time_s);
  void reset(const Pose&) override {}
  void reference_torques(const ControlInput& input, std::span<Torques> out) noexcept override;
  [[nodiscard]] std::string_view name() const override { return "model-inverse"; }

 private:
  plant::Parameters parameters_;
  double ts_;
};

}  // namespace anpc::control
