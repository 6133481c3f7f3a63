// A plant of one's own: a unicycle whose wheels slip, written here and not in the library, driven
// by the recipe. The identifier learns it from its own excitation data, the controller tracks the
// paper's lemniscate on it, and the same optimiser on the nominal model and linear MPC run on it
// for comparison (exit code 3 when a run loses the robot). Any plant that implements
// plant::Plant (a robot's driver, another simulator) plugs in the same way: Engine::Custom and a
// factory in the scenario's EngineSettings, and every plant of the run comes from it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "anpc/plant/plants.hpp"
#include "anpc/recipe/run.hpp"

namespace {
using namespace anpc;

// A rigid body on two wheels with inertia; each wheel pushes the ground with a force that grows
// with its slip speed (r phi_dot - the ground speed under it) up to the friction limit mu N.
// The scenario's parameters (mass, yaw inertia, axle, wheel radius) are the robot's, so the
// controllers' nominal model is close but not the same: it knows neither the wheels' inertia nor
// the slip. The disturbance and the events of the settings are left out; the torque limits apply.
class SlippingUnicycle final : public plant::Plant {
 public:
  explicit SlippingUnicycle(const plant::Robot::Settings& settings)
      : p_(settings.parameters), limits_(settings.limits) {}

  void reset(const PlantState& state, double t_s) override {
    state_ = state;
    t_s_ = t_s;
    const double half = 0.5 * p_.axle_length_m;
    wheel_ = {(state.v_mps - state.omega_radps * half) / p_.wheel_radius_m,
              (state.v_mps + state.omega_radps * half) / p_.wheel_radius_m};
    peak_slip_mps_ = 0.0;
  }

  Torques step(const Torques& tau_command, double ts_s, std::span<Pose> poses) override {
    const Torques tau = limits_.clamp(tau_command);
    const int steps = std::max(1, static_cast<int>(std::ceil(ts_s / kStep_s)));
    const double h = ts_s / steps;
    const double half = 0.5 * p_.axle_length_m, r = p_.wheel_radius_m;
    const double most_force_N = kFriction * p_.mass_kg * 9.81 / 2.0;
    peak_slip_mps_ = 0.0;
    std::size_t next_pose = 0;
    for (int k = 1; k <= steps; ++k) {
      // Ground speeds under the wheels, and each wheel's traction force.
      const double ground[2] = {state_.v_mps - state_.omega_radps * half,
                                state_.v_mps + state_.omega_radps * half};
      double force[2];
      for (int w = 0; w < 2; ++w) {
        const double slip = r * wheel_[w] - ground[w];
        force[w] = std::clamp(kTractionStiffness * slip, -most_force_N, most_force_N);
        peak_slip_mps_ = std::max(peak_slip_mps_, std::abs(slip));
        wheel_[w] += h * (tau[w] - r * force[w]) / kWheelInertia;
      }
      // Semi-implicit Euler: the velocities first, then the pose with them.
      state_.v_mps += h * (force[0] + force[1]) / p_.mass_kg;
      state_.omega_radps += h * (force[1] - force[0]) * half / p_.inertia_kgm2;
      state_.theta_rad += h * state_.omega_radps;
      state_.x_m += h * state_.v_mps * std::cos(state_.theta_rad);
      state_.y_m += h * state_.v_mps * std::sin(state_.theta_rad);
      state_.wheel_angle_right_rad += h * wheel_[0];
      state_.wheel_angle_left_rad += h * wheel_[1];
      // The poses at equal fractions of the sample.
      while (next_pose < poses.size() &&
             k * poses.size() >= (next_pose + 1) * static_cast<std::size_t>(steps)) {
        poses[next_pose++] = state_.pose();
      }
    }
    t_s_ += ts_s;
    return tau;
  }

  [[nodiscard]] const PlantState& state() const override { return state_; }
  [[nodiscard]] Eigen::Vector2d wheel_speeds_radps() const override { return wheel_; }
  [[nodiscard]] double time_s() const override { return t_s_; }
  [[nodiscard]] plant::TorqueLimits torque_limits() const override { return limits_; }
  [[nodiscard]] double last_peak_slip_mps() const override { return peak_slip_mps_; }
  [[nodiscard]] int substeps_per_sample() const override { return 10; }

 private:
  static constexpr double kStep_s = 2e-4;            // integration step
  static constexpr double kWheelInertia = 2e-5;      // each wheel's [kg m^2]
  static constexpr double kTractionStiffness = 5.0;  // force per slip speed [N / (m/s)]
  static constexpr double kFriction = 0.6;           // tyre on floor
  plant::Parameters p_;
  plant::TorqueLimits limits_;
  PlantState state_;
  Eigen::Vector2d wheel_{0.0, 0.0};
  double t_s_ = 0.0;
  double peak_slip_mps_ = 0.0;
};

}  // namespace

int main() {
  sim::Scenario scenario = sim::paper_lemniscate();
  // Within what the tyres carry (0.6 x 0.65 kg x g / 2 x 33 mm = 0.063 N m a wheel): the
  // controllers and the excitation keep to it.
  scenario.robot.limits.max_abs_right_Nm = 0.05;
  scenario.robot.limits.max_abs_left_Nm = 0.05;
  scenario.engine.engine = plant::Engine::Custom;
  scenario.engine.custom = std::make_shared<const plant::PlantFactory>(
      [](const plant::Robot::Settings& settings) -> std::unique_ptr<plant::Plant> {
        return std::make_unique<SlippingUnicycle>(settings);
      });

  std::printf("the paper's lemniscate on a slipping unicycle (RMS after 10 s, x / y, mm):\n");
  int lost = 0;
  const auto run = [&](const char* name, recipe::ControllerSpec spec) {
    // Trains the identifier on this plant's excitation data and the feedforward through it.
    const recipe::Run r = recipe::run(scenario, spec);
    const sim::Metrics& m = r.run.metrics;
    std::printf("  %-14s %6.2f / %6.2f   peak slip %.1f mm/s%s\n", name,
                1e3 * m.rms_after_transient.x(), 1e3 * m.rms_after_transient.y(),
                1e3 * m.peak_slip_speed_mps, m.lost ? "   LOST" : "");
    if (r.identifier_check && spec.predictor == recipe::PredictorKind::Neural &&
        spec.kind == recipe::ControllerKind::Anpc) {
      std::printf("  %-14s identifier, %d samples ahead: %.2f mm RMS\n", "",
                  r.identifier_check->steps, 1e3 * r.identifier_check->rms_position_error_m);
    }
    lost += m.lost ? 1 : 0;
  };
  recipe::ControllerSpec anpc = recipe::tuned_controller();
  run("anpc", anpc);
  recipe::ControllerSpec nominal = anpc;
  nominal.predictor = recipe::PredictorKind::Nominal;
  run("anpc-nominal", nominal);
  recipe::ControllerSpec linear_mpc = anpc;
  linear_mpc.kind = recipe::ControllerKind::LinearMpc;
  run("linear-mpc", linear_mpc);
  return lost > 0 ? 3 : 0;
}
