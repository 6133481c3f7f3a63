// The state estimator: its EKF against a textbook Kalman filter on a linear predictor, the
// compensation of a known pose delay, the fusion of wheel encoders, lost samples, the Jacobians
// of the predictors' mean velocity, its allocation-free update and its settings.
#include "anpc/estimation/state_estimator.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iterator>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "../ident/test_models.hpp"
#include "../plant/torque_sequence.hpp"
#include "anpc/control/nominal_predictor.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/ident/model.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/plant/sensor.hpp"
#include "anpc_test/allocation_counter.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "anpc_test/finite_difference.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using anpc::control::NominalPredictor;
using anpc::estimation::EstimatorKind;
using anpc::estimation::EstimatorSettings;
using anpc::estimation::StateEstimator;
namespace plant = anpc::plant;
namespace ident = anpc::ident;

constexpr double kTs = 0.5;

std::string scientific(double x) {
  std::ostringstream out;
  out << std::scientific << std::setprecision(2) << x;
  return out.str();
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Matrix5 = Eigen::Matrix<double, 5, 5>;
using Matrix52 = Eigen::Matrix<double, 5, 2>;
using Vector5 = Eigen::Matrix<double, 5, 1>;

// ---- A linear predictor: z_next = A z + B tau, mean velocity H_v z + D tau -------------------

Matrix5 linear_a() {
  Matrix5 a;
  a << 1.0, 0.0, 0.0, 0.5, 0.0,   //
      0.0, 1.0, 0.05, 0.1, 0.0,   //
      0.0, 0.0, 1.0, 0.0, 0.5,    //
      0.0, 0.0, 0.0, 0.95, 0.02,  //
      0.0, 0.0, 0.0, -0.01, 0.9;
  return a;
}
Matrix52 linear_b() {
  Matrix52 b;
  b << 0.01, 0.02,  //
      -0.01, 0.01,  //
      -0.05, 0.05,  //
      0.2, 0.2,     //
      -0.3, 0.3;
  return b;
}
Eigen::Matrix2d linear_d() {
  Eigen::Matrix2d d;
  d << -0.1, -0.1,  //
      0.15, -0.15;
  return d;
}

class LinearPredictor final : public anpc::control::Predictor {
 public:
  [[nodiscard]] int state_size() const override { return 5; }
  void reset(const Pose& initial) override {
    z_.setZero();
    z_.head<3>() = initial;
  }
  void observe(const Pose& measured, const Torques& last_applied) noexcept override {
    if (measured.allFinite()) {
      z_.head<3>() = measured;
    } else {
      z_ = a_ * z_ + b_ * last_applied;
    }
  }
  void current_state(Eigen::Ref<Eigen::VectorXd> z) const noexcept override { z = z_; }
  void step(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
            Eigen::Ref<Eigen::VectorXd> z_next, Eigen::MatrixXd* d_next_d_state,
            Eigen::MatrixXd* d_next_d_tau) const noexcept override {
    z_next.noalias() = a_ * z + b_ * tau;
    if (d_next_d_state) *d_next_d_state = a_;
    if (d_next_d_tau) *d_next_d_tau = b_;
  }
  void step_sensitivity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& tau,
                        Eigen::Ref<Eigen::VectorXd> z_next,
                        const Eigen::Ref<const Eigen::MatrixXd>& d_state_d_u,
                        Eigen::Ref<Eigen::MatrixXd> d_next_d_u,
                        Eigen::MatrixXd* d_next_d_tau) const noexcept override {
    z_next.noalias() = a_ * z + b_ * tau;
    d_next_d_u.noalias() = a_ * d_state_d_u;
    if (d_next_d_tau) *d_next_d_tau = b_;
  }
  bool mean_velocity(const Eigen::Ref<const Eigen::VectorXd>& z, const Torques& last_tau,
                     Eigen::Vector2d& velocity,
                     Eigen::MatrixXd* d_velocity_d_state) const noexcept override {
    velocity = z.segment<2>(3) + d_ * last_tau;
    if (d_velocity_d_state) {
      d_velocity_d_state->setZero();
      (*d_velocity_d_state)(0, 3) = 1.0;
      (*d_velocity_d_state)(1, 4) = 1.0;
    }
    return true;
  }

 private:
  Matrix5 a_ = linear_a();
  Matrix52 b_ = linear_b();
  Eigen::Matrix2d d_ = linear_d();
  Vector5 z_ = Vector5::Zero();
};

// Settings for the closed-form comparison, chosen so that the test can write Q_tau and the
// encoders' R down exactly instead of repeating the .cpp's arithmetic:
//  * the catalogue robot has M = 2, r = 1, I = 1, L = 1/2, so an unknown acceleration (a_v, a_w)
//    is the torques tau_R + tau_L = a_v M r = 2 a_v, tau_L - tau_R = a_w 2 r I / L = 4 a_w, i.e.
//    tau_R = a_v - 2 a_w, tau_L = a_v + 2 a_w; with std 1/2 and 1/8 on a_v and a_w,
//    Q_tau = [[1/4 + 1/16, 1/4 - 1/16], [1/4 - 1/16, 1/4 + 1/16]], exact in binary (M r differs
//    from 2 r I / L and std(a_v) from std(a_w), so a mix-up of the two channels shows);
//  * the wheel speeds (w_R, w_L) give v = r (w_R + w_L) / 2, omega = r (w_L - w_R) / L; with
//    independent noise of std 1/4 per wheel and no quantisation (cpr = 0),
//    R_v = diag(2 (1/2)^2, 2 2^2) / 16 = diag(1/32, 1/2), exact too;
//  * every standard deviation is well above the estimator's floor of 1e-6.
EstimatorSettings closed_form_settings(int delay) {
  EstimatorSettings s;
  s.kind = EstimatorKind::Ekf;
  s.sample_time_s = kTs;
  s.delay_samples = delay;
  s.pose_std_position_m = 0.05;
  s.pose_std_heading_rad = 0.03;
  s.use_encoders = true;
  s.wheel_speed_std_radps = 0.25;
  s.counts_per_revolution = 0;
  s.process_linear_acceleration_std_mps2 = 0.5;
  s.process_angular_acceleration_std_radps2 = 0.125;
  s.process_position_std_m = 0.01;
  s.process_heading_std_rad = 0.02;
  s.initial_position_std_m = 0.1;
  s.initial_heading_std_rad = 0.05;
  s.nominal.mass_kg = 2.0;
  s.nominal.wheel_radius_m = 1.0;
  s.nominal.inertia_kgm2 = 1.0;
  s.nominal.axle_length_m = 0.5;
  return s;
}

// The textbook (linear) Kalman filter, written from the equations with joint measurement
// updates (the estimator updates the encoders and the pose one after the other).
struct TextbookKalman {
  Matrix5 a = linear_a();
  Matrix52 b = linear_b();
  Eigen::Matrix2d d = linear_d();
  Eigen::Matrix2d q_tau;
  Matrix5 q_pose = Matrix5::Zero();
  Eigen::Matrix3d r_pose = Eigen::Matrix3d::Zero();
  Eigen::Matrix2d r_velocity = Eigen::Matrix2d::Zero();
  Vector5 x = Vector5::Zero();
  Matrix5 p = Matrix5::Zero();

  explicit TextbookKalman(const Pose& initial) {
    q_tau << 0.3125, 0.1875, 0.1875, 0.3125;
    q_pose.diagonal().head<3>() << 0.01 * 0.01, 0.01 * 0.01, 0.02 * 0.02;
    r_pose.diagonal() << 0.05 * 0.05, 0.05 * 0.05, 0.03 * 0.03;
    r_velocity.diagonal() << 1.0 / 32.0, 1.0 / 2.0;
    x.head<3>() = initial;
    p.diagonal().head<3>() << 0.1 * 0.1, 0.1 * 0.1, 0.05 * 0.05;
  }
  void predict(const Torques& tau) {
    x = a * x + b * tau;
    p = a * p * a.transpose() + b * q_tau * b.transpose() + q_pose;
  }
  // Any of the pose and the (v, omega) of the wheels, in one update.
  void update(const Pose* pose, const Eigen::Vector2d* velocity, const Torques& last_tau) {
    const int m = (pose ? 3 : 0) + (velocity ? 2 : 0);
    if (m == 0) return;
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(m, 5), r = Eigen::MatrixXd::Zero(m, m);
    Eigen::VectorXd innovation(m);
    int row = 0;
    if (pose) {
      h.block<3, 3>(0, 0).setIdentity();
      r.block<3, 3>(0, 0) = r_pose;
      innovation.head<3>() = *pose - x.head<3>();
      row = 3;
    }
    if (velocity) {
      h(row, 3) = 1.0;
      h(row + 1, 4) = 1.0;
      r.block<2, 2>(row, row) = r_velocity;
      innovation.segment<2>(row) = *velocity - (x.segment<2>(3) + d * last_tau);
    }
    const Eigen::MatrixXd s = h * p * h.transpose() + r;
    const Eigen::MatrixXd k = p * h.transpose() * s.inverse();
    x += k * innovation;
    const Matrix5 updated = (Matrix5::Identity() - k * h) * p;
    p = 0.5 * (updated + updated.transpose());
  }
};

// (v, omega) from wheel speeds on the closed-form robot (r = 1, L = 1/2), and back.
Eigen::Vector2d velocity_of_wheels(const Eigen::Vector2d& w) {
  return {(w.x() + w.y()) / 2.0, 2.0 * (w.y() - w.x())};
}
Eigen::Vector2d wheels_of_velocity(const Eigen::Vector2d& v) {
  return {v.x() - v.y() / 4.0, v.x() + v.y() / 4.0};
}

// The EKF on a linear model is the Kalman filter: every estimate and covariance agrees with the
// textbook filter, with and without a pose delay (the filter d samples behind, its estimate
// predicted forward with the stored torques and the encoders of those samples), with a lost
// pose and a sample without wheel speeds in the log.
TEST(StateEstimator, EkfOnALinearModelIsTheTextbookKalmanFilter) {
  for (const int delay : {0, 2}) {
    SCOPED_TRACE(::testing::Message() << "delay " << delay);
    constexpr int kSamples = 60;
    const Pose initial(0.3, -0.2, 0.1);
    std::mt19937_64 rng(20240501 + static_cast<unsigned>(delay));
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);

    // The truth: the linear model with process noise, and its noisy measurements.
    std::vector<Torques> tau(kSamples);
    for (auto& t : tau) t = {uniform(rng), uniform(rng)};
    std::vector<Vector5> truth(kSamples + 1);
    truth[0].setZero();
    truth[0].head<3>() = initial;
    for (int k = 0; k < kSamples; ++k) {
      Vector5 w;
      for (int i = 0; i < 5; ++i) w[i] = 0.01 * normal(rng);
      truth[k + 1] = linear_a() * truth[k] + linear_b() * tau[k] + w;
    }
    std::vector<plant::Measurement> measured(kSamples + 1);
    for (int k = 0; k <= kSamples; ++k) {
      plant::Measurement& m = measured[k];
      m.pose = truth[std::max(k - delay, 0)].head<3>();
      m.pose += Pose(0.05 * normal(rng), 0.05 * normal(rng), 0.03 * normal(rng));
      m.has_wheel_speeds = true;
      if (k > 0) {
        const Eigen::Vector2d v = truth[k].segment<2>(3) + linear_d() * tau[k - 1];
        m.wheel_speeds_radps =
            wheels_of_velocity(v) + Eigen::Vector2d(0.25 * normal(rng), 0.25 * normal(rng));
      }
    }
    measured[17].pose.setConstant(kNaN);    // a lost pose
    measured[23].has_wheel_speeds = false;  // a sample without encoders

    LinearPredictor predictor;
    StateEstimator estimator(closed_form_settings(delay), predictor);
    ASSERT_TRUE(estimator.fuses_encoders());
    estimator.reset(initial);
    TextbookKalman kf(initial);
    double worst_state = 0.0, worst_covariance = 0.0;
    for (int k = 0; k <= kSamples; ++k) {
      SCOPED_TRACE(::testing::Message() << "sample " << k);
      const Torques last = k > 0 ? tau[k - 1] : Torques::Zero();
      const Status status = estimator.update(measured[k], last);
      EXPECT_EQ(status, measured[k].pose.allFinite() ? Status::Ok : Status::InvalidInput);

      // The textbook filter at j = max(k - d, 0), where the pose measured now belongs.
      const int j = std::max(k - delay, 0);
      Matrix5 predicted = kf.p;
      if (k - delay >= 1) {
        kf.predict(tau[j - 1]);
        predicted = kf.p;
      }
      const Eigen::Vector2d velocity_j = velocity_of_wheels(measured[j].wheel_speeds_radps);
      const bool wheels_j = k - delay >= 1 && measured[j].has_wheel_speeds;
      const Pose pose = measured[k].pose;
      kf.update(pose.allFinite() ? &pose : nullptr, wheels_j ? &velocity_j : nullptr,
                j > 0 ? tau[j - 1] : Torques::Zero());
      // Forward to k with the torques and the encoders of samples j + 1 .. k.
      TextbookKalman forward = kf;
      for (int i = j; i < k; ++i) {
        forward.predict(tau[i]);
        const Eigen::Vector2d velocity = velocity_of_wheels(measured[i + 1].wheel_speeds_radps);
        if (measured[i + 1].has_wheel_speeds) forward.update(nullptr, &velocity, tau[i]);
      }
      EXPECT_MATRIX_NEAR(estimator.state(), forward.x, 1e-9);
      EXPECT_MATRIX_NEAR(estimator.covariance(), kf.p, 1e-9);
      if (k - delay >= 1) {
        EXPECT_MATRIX_NEAR(estimator.last_predicted_covariance(), predicted, 1e-9);
      }
      worst_state = std::max(worst_state, (estimator.state() - forward.x).cwiseAbs().maxCoeff());
      worst_covariance =
          std::max(worst_covariance, (estimator.covariance() - kf.p).cwiseAbs().maxCoeff());
    }
    RecordProperty("worst_state_difference_delay_" + std::to_string(delay),
                   scientific(worst_state));
    RecordProperty("worst_covariance_difference_delay_" + std::to_string(delay),
                   scientific(worst_covariance));
  }
}

// ---- The nominal robot ------------------------------------------------------------------------

NominalPredictor nominal_predictor() {
  NominalPredictor::Settings s;
  s.sample_time_s = kTs;
  return NominalPredictor(s);
}

Vector5 true_state(const PlantState& s) {
  return (Vector5() << s.x_m, s.y_m, s.theta_rad, s.v_mps, s.omega_radps).finished();
}

const Pose kStart(0.75, -0.25, 0.4);

std::vector<Torques> prbs_torques(int samples, std::uint64_t seed) {
  return anpc_test::bounded_prbs_torques(samples, {.seed = seed});
}

struct RunLog {
  std::vector<Vector5> estimate, truth;
  std::vector<Status> status;
};

// Runs the undisturbed robot under `torques` through `sensor_settings` and an estimator with
// `settings` on the nominal model; sample k's estimate and true state.
RunLog run_nominal(const plant::SensorSettings& sensor_settings, const EstimatorSettings& settings,
                   const std::vector<Torques>& torques) {
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
  plant::PoseSensor sensor(sensor_settings);
  sensor.reset(robot.state());
  NominalPredictor predictor = nominal_predictor();
  StateEstimator estimator(settings, predictor);
  estimator.reset(kStart);
  RunLog run;
  Torques last = Torques::Zero();
  for (std::size_t k = 0;; ++k) {
    const plant::Measurement m = sensor.measure(robot.state(), k == 0 ? 0.0 : kTs);
    run.status.push_back(estimator.update(m, last));
    run.estimate.push_back(estimator.state());
    run.truth.push_back(true_state(robot.state()));
    if (k == torques.size()) break;
    last = robot.step(torques[k], kTs);
  }
  return run;
}

EstimatorSettings ekf_for(const plant::SensorSettings& sensor, int estimator_delay) {
  EstimatorSettings s = EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{});
  s.kind = EstimatorKind::Ekf;  // also for the ideal sensor of the reference run
  s.delay_samples = estimator_delay;
  return s;
}

// With the exact model and exact (but late) poses, compensating the delay gives at every sample
// k >= d the estimate of the undelayed run, the present state: the filter runs d samples behind
// and predicts forward with the torques applied since (and, with encoders, fuses the wheel
// speeds of those samples in order). Without compensation the estimate lags by d samples.
TEST(StateEstimator, ACompensatedDelayGivesTheUndelayedEstimate) {
  const std::vector<Torques> torques = prbs_torques(60, 5);
  for (const bool encoders : {false, true}) {
    plant::SensorSettings on_time;
    on_time.encoders.enabled = encoders;  // exact wheel speeds (no noise, not quantised)
    const RunLog reference = run_nominal(on_time, ekf_for(on_time, 0), torques);
    for (const int delay : {1, 2}) {
      SCOPED_TRACE(::testing::Message() << "encoders " << encoders << " delay " << delay);
      plant::SensorSettings late = on_time;
      late.delay_samples = delay;
      const RunLog compensated = run_nominal(late, ekf_for(late, delay), torques);
      const RunLog uncompensated = run_nominal(late, ekf_for(late, 0), torques);
      double worst = 0.0, worst_truth = 0.0, lag = 0.0;
      for (std::size_t k = static_cast<std::size_t>(delay); k < reference.estimate.size(); ++k) {
        SCOPED_TRACE(::testing::Message() << "sample " << k);
        EXPECT_EQ(compensated.status[k], Status::Ok);
        EXPECT_MATRIX_NEAR(compensated.estimate[k], reference.estimate[k], 1e-9);
        worst = std::max(worst, (compensated.estimate[k] - reference.estimate[k]).norm());
        worst_truth = std::max(worst_truth, (reference.estimate[k] - reference.truth[k]).norm());
        lag = std::max(lag, (uncompensated.estimate[k] - reference.estimate[k]).norm());
      }
      // Both are the present state, to the integrator's accuracy.
      EXPECT_LT(worst_truth, 1e-8);
      // The test has teeth: the uncompensated estimate is the pose of d samples ago.
      EXPECT_GT(lag, 0.05);
      RecordProperty(
          "delay_" + std::to_string(delay) + (encoders ? "_encoders" : "") + "_worst_difference",
          scientific(worst));
    }
  }
}

double rms_velocity_error(const RunLog& run, int component) {
  double sum = 0.0;
  for (std::size_t k = 1; k < run.estimate.size(); ++k) {
    sum += std::pow(run.estimate[k][component] - run.truth[k][component], 2);
  }
  return std::sqrt(sum / static_cast<double>(run.estimate.size() - 1));
}

// Wheel encoders measure the velocity directly where the pose only gives it through differences
// of noisy positions: with them the velocity estimate's RMS error is lower (the same sensor and
// its draws in both runs; only the estimator's use_encoders differs). The filter is given a
// process noise that allows for some model error (set here, not the defaults, so that tuning the
// defaults does not move the test; with the exact model and a tiny process noise the filter
// leans on the model and the encoders add less). With the encoders of configs/robustness
// (0.05 rad/s, 512 counts/rev) the gain is large on v (measured ratio 0.17) but small on omega
// (0.91): the short axle turns each wheel's error into an omega error of r sqrt(2) / L = 0.44
// times it, about what the heading differences give. Finer encoders (0.01 rad/s) help omega
// clearly too (measured 0.05 on v, 0.37 on omega).
TEST(StateEstimator, EncodersLowerTheVelocityError) {
  struct Case {
    double noise_std_radps, v_ratio_below, omega_ratio_below;
  };
  for (const Case c : {Case{0.05, 0.3, 1.0}, Case{0.01, 0.1, 0.5}}) {
    SCOPED_TRACE(::testing::Message() << "encoder noise " << c.noise_std_radps);
    plant::SensorSettings sensor;
    sensor.noise_std_position_m = 0.01;
    sensor.noise_std_heading_rad = 0.02;
    sensor.encoders = {
        .enabled = true, .noise_std_radps = c.noise_std_radps, .counts_per_revolution = 512};
    sensor.seed = 7;
    const std::vector<Torques> torques = prbs_torques(200, 11);
    EstimatorSettings with = EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{});
    ASSERT_EQ(with.kind, EstimatorKind::Ekf);
    with.process_linear_acceleration_std_mps2 = 0.02;
    with.process_angular_acceleration_std_radps2 = 0.05;
    with.process_position_std_m = 2e-4;
    with.process_heading_std_rad = 2e-4;
    EstimatorSettings without = with;
    without.use_encoders = false;
    const RunLog fused = run_nominal(sensor, with, torques);
    const RunLog pose_only = run_nominal(sensor, without, torques);
    const double v_ratio = rms_velocity_error(fused, 3) / rms_velocity_error(pose_only, 3);
    const double w_ratio = rms_velocity_error(fused, 4) / rms_velocity_error(pose_only, 4);
    const std::string tag = "encoder_noise_" + scientific(c.noise_std_radps);
    RecordProperty(tag + "_v_rms_with", scientific(rms_velocity_error(fused, 3)));
    RecordProperty(tag + "_v_rms_without", scientific(rms_velocity_error(pose_only, 3)));
    RecordProperty(tag + "_omega_rms_with", scientific(rms_velocity_error(fused, 4)));
    RecordProperty(tag + "_omega_rms_without", scientific(rms_velocity_error(pose_only, 4)));
    EXPECT_LT(v_ratio, c.v_ratio_below);
    EXPECT_LT(w_ratio, c.omega_ratio_below);
  }
}

// ---- Lost samples and the pass-through ------------------------------------------------------

// A lost pose (NaN): InvalidInput, the estimate stays finite and is the model's prediction
// from the last one (no encoders), its covariance grows; the next pose is taken again. Non-finite
// torques: InvalidInput and the estimate is kept.
TEST(StateEstimator, ALostPoseIsPredictedThrough) {
  plant::SensorSettings sensor;
  sensor.noise_std_position_m = 0.01;
  sensor.noise_std_heading_rad = 0.01;
  sensor.seed = 3;
  const std::vector<Torques> torques = prbs_torques(30, 2);
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
  plant::PoseSensor pose_sensor(sensor);
  pose_sensor.reset(robot.state());
  NominalPredictor predictor = nominal_predictor();
  const NominalPredictor twin = nominal_predictor();
  StateEstimator estimator(EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{}),
                           predictor);
  estimator.reset(kStart);
  Torques last = Torques::Zero();
  for (std::size_t k = 0; k <= torques.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "sample " << k);
    plant::Measurement m = pose_sensor.measure(robot.state(), k == 0 ? 0.0 : kTs);
    const bool lost = k == 10 || k == 11 || k == 20;
    if (lost) m.pose.setConstant(kNaN);
    const Eigen::VectorXd before = estimator.state();
    const double trace_before = estimator.covariance().trace();
    const Status status = estimator.update(m, last);
    ASSERT_TRUE(estimator.state().allFinite());
    ASSERT_TRUE(estimator.covariance().allFinite());
    if (lost) {
      EXPECT_EQ(status, Status::InvalidInput);
      Eigen::VectorXd predicted(5);
      twin.step(before, last, predicted, nullptr, nullptr);
      EXPECT_MATRIX_NEAR(estimator.state(), predicted, 1e-12);
      EXPECT_MATRIX_NEAR(estimator.covariance(), estimator.last_predicted_covariance(), 0.0);
      EXPECT_GT(estimator.covariance().trace(), trace_before);
    } else {
      EXPECT_EQ(status, Status::Ok);
      if (k > 0) {
        EXPECT_LT(estimator.covariance().trace(), estimator.last_predicted_covariance().trace());
      }
    }
    // The estimate keeps following the robot through the gaps.
    EXPECT_LT((estimator.pose() - robot.state().pose()).head<2>().norm(), 0.05);
    if (k == torques.size()) break;
    last = robot.step(torques[k], kTs);
  }
  // Non-finite torques are taken as none, so that the filter stays on the sensor's time line:
  // the same estimate as from zero torques, with InvalidInput to say so.
  plant::Measurement m;
  m.pose = robot.state().pose();
  StateEstimator twin_filter = estimator;
  EXPECT_EQ(estimator.update(m, Torques(kNaN, 0.0)), Status::InvalidInput);
  EXPECT_EQ(twin_filter.update(m, Torques::Zero()), Status::Ok);
  EXPECT_MATRIX_NEAR(estimator.state(), twin_filter.state(), 0.0);
  EXPECT_TRUE(estimator.state().allFinite());
}

// A lost pose with a delay and encoders: still InvalidInput and a finite estimate that keeps
// tracking (the encoders and the model carry it), and Ok again after.
TEST(StateEstimator, ALostPoseWithDelayAndEncodersKeepsTracking) {
  plant::SensorSettings sensor;
  sensor.noise_std_position_m = 0.01;
  sensor.noise_std_heading_rad = 0.01;
  sensor.delay_samples = 2;
  sensor.encoders = {.enabled = true, .noise_std_radps = 0.05, .counts_per_revolution = 512};
  const std::vector<Torques> torques = prbs_torques(40, 4);
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
  plant::PoseSensor pose_sensor(sensor);
  pose_sensor.reset(robot.state());
  NominalPredictor predictor = nominal_predictor();
  StateEstimator estimator(EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{}),
                           predictor);
  ASSERT_TRUE(estimator.fuses_encoders());
  estimator.reset(kStart);
  Torques last = Torques::Zero();
  for (std::size_t k = 0; k <= torques.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "sample " << k);
    plant::Measurement m = pose_sensor.measure(robot.state(), k == 0 ? 0.0 : kTs);
    const bool lost = k >= 15 && k < 18;
    if (lost) m.pose.setConstant(kNaN);
    EXPECT_EQ(estimator.update(m, last), lost ? Status::InvalidInput : Status::Ok);
    ASSERT_TRUE(estimator.state().allFinite());
    EXPECT_LT((estimator.pose() - robot.state().pose()).head<2>().norm(), 0.05);
    if (k == torques.size()) break;
    last = robot.step(torques[k], kTs);
  }
}

// EstimatorKind::None is the predictor's own observe, lost samples included: the estimate is what
// a twin predictor fed the same measurements holds.
TEST(StateEstimator, NoneIsThePredictorsObserve) {
  plant::SensorSettings sensor;
  sensor.noise_std_position_m = 0.005;
  sensor.seed = 9;
  const std::vector<Torques> torques = prbs_torques(30, 6);
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
  plant::PoseSensor pose_sensor(sensor);
  pose_sensor.reset(robot.state());
  NominalPredictor predictor = nominal_predictor();
  NominalPredictor twin = nominal_predictor();
  EstimatorSettings settings = EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{});
  settings.kind = EstimatorKind::None;
  StateEstimator estimator(settings, predictor);
  EXPECT_EQ(&estimator.predictor(), &predictor);
  estimator.reset(kStart);
  twin.reset(kStart);
  Torques last = Torques::Zero();
  Eigen::VectorXd z(5);
  for (std::size_t k = 0; k <= torques.size(); ++k) {
    SCOPED_TRACE(::testing::Message() << "sample " << k);
    plant::Measurement m = pose_sensor.measure(robot.state(), k == 0 ? 0.0 : kTs);
    const bool lost = k == 7 || k == 8 || k == 21;
    if (lost) m.pose.setConstant(kNaN);
    EXPECT_EQ(estimator.update(m, last), lost ? Status::InvalidInput : Status::Ok);
    twin.observe(m.pose, last);
    twin.current_state(z);
    EXPECT_MATRIX_NEAR(estimator.state(), z, 0.0);
    if (k == torques.size()) break;
    last = robot.step(torques[k], kTs);
  }
}

// The header documents the pass-through's covariance as zero (there is no filter).
TEST(StateEstimator, NoneHasAZeroCovariance) {
  NominalPredictor predictor = nominal_predictor();
  EstimatorSettings settings;
  settings.kind = EstimatorKind::None;
  StateEstimator estimator(settings, predictor);
  estimator.reset(kStart);
  plant::Measurement m;
  m.pose = kStart;
  EXPECT_EQ(estimator.update(m, Torques::Zero()), Status::Ok);
  EXPECT_MATRIX_NEAR(estimator.covariance(), Eigen::MatrixXd::Zero(5, 5), 0.0);
}

// ---- Mean velocity: values and Jacobians ----------------------------------------------------

// NominalPredictor::mean_velocity is the mean (v, omega) over the sample that ended in z: on the
// undisturbed plant it is the wheels' mean speeds (r (dphi_R + dphi_L) / 2, dtheta) / Ts; its
// Jacobian matches central differences.
TEST(MeanVelocity, NominalIsTheMeanOverTheSampleWithItsJacobian) {
  const NominalPredictor p = nominal_predictor();
  const plant::Parameters geometry;
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const Torques& tau : prbs_torques(40, 8)) {
    const PlantState before = robot.state();
    robot.step(tau, kTs);
    const PlantState& after = robot.state();
    const Eigen::Vector2d expected(
        geometry.wheel_radius_m *
            ((after.wheel_angle_right_rad - before.wheel_angle_right_rad) +
             (after.wheel_angle_left_rad - before.wheel_angle_left_rad)) /
            (2.0 * kTs),
        (after.theta_rad - before.theta_rad) / kTs);
    Eigen::Vector2d velocity;
    Eigen::MatrixXd jacobian(2, 5);
    const Eigen::VectorXd z = true_state(after);
    ASSERT_TRUE(p.mean_velocity(z, tau, velocity, &jacobian));
    EXPECT_MATRIX_NEAR(velocity, expected, 1e-12);
    // Jacobian at a perturbed state too (nothing depends on where z is).
    Eigen::VectorXd z_off = z;
    for (int i = 0; i < 5; ++i) z_off[i] += 0.3 * u(rng);
    ASSERT_TRUE(p.mean_velocity(z_off, tau, velocity, &jacobian));
    EXPECT_TRUE(anpc_test::check_jacobian(
        [&](const Eigen::VectorXd& zz) {
          Eigen::Vector2d out;
          (void)p.mean_velocity(zz, tau, out, nullptr);
          return Eigen::VectorXd(out);
        },
        z_off, jacobian, 1e-7, 1e-9));
  }
}

// PostureIdentifier::mean_velocity (increment form, arc coordinates) is o(k-1) / Ts: after two
// poses on a circle of radius R, (R phi, phi) / Ts. Its Jacobian matches central differences;
// the paper form and robot-frame coordinates do not carry it.
TEST(MeanVelocity, IdentifierIsTheLastArcOverTheSampleWithItsJacobian) {
  ident::PostureIdentifier id(ident::IdentifierModel::untrained(
      ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 4, true, kTs, 17));
  const int n = id.state_size();
  const double radius = 0.8, phi = 0.3;
  const Pose p0(0.4, -0.2, 0.7);
  const Pose p1(p0.x() + radius * (std::sin(p0.z() + phi) - std::sin(p0.z())),
                p0.y() + radius * (std::cos(p0.z()) - std::cos(p0.z() + phi)), p0.z() + phi);
  id.reset(p0);
  id.observe(p1, {0.01, 0.02});
  Eigen::VectorXd z(n);
  id.current_state(z);
  Eigen::Vector2d velocity;
  Eigen::MatrixXd jacobian(2, n);
  ASSERT_TRUE(id.mean_velocity(z, {0.01, 0.02}, velocity, &jacobian));
  EXPECT_MATRIX_NEAR(velocity, Eigen::Vector2d(radius * phi / kTs, phi / kTs), 1e-12);

  std::mt19937 rng(21);
  std::normal_distribution<double> normal(0.0, 0.5);
  for (int trial = 0; trial < 10; ++trial) {
    Eigen::VectorXd zr(n);
    for (int i = 0; i < n; ++i) zr[i] = normal(rng);
    const Torques tau(normal(rng), normal(rng));
    ASSERT_TRUE(id.mean_velocity(zr, tau, velocity, &jacobian));
    EXPECT_TRUE(anpc_test::check_jacobian(
        [&](const Eigen::VectorXd& zz) {
          Eigen::Vector2d out;
          (void)id.mean_velocity(zz, tau, out, nullptr);
          return Eigen::VectorXd(out);
        },
        zr, jacobian, 1e-7, 1e-9));
  }

  ident::PostureIdentifier paper(ident::IdentifierModel::untrained(
      ident::ModelForm::Paper, ident::IncrementCoordinates::Arc, 4, true, kTs, 17));
  ident::PostureIdentifier robot_frame(ident::IdentifierModel::untrained(
      ident::ModelForm::Increment, ident::IncrementCoordinates::RobotFrame, 4, true, kTs, 17));
  Eigen::VectorXd zp = Eigen::VectorXd::Zero(paper.state_size());
  Eigen::VectorXd zf = Eigen::VectorXd::Zero(robot_frame.state_size());
  EXPECT_FALSE(paper.mean_velocity(zp, Torques::Zero(), velocity, nullptr));
  EXPECT_FALSE(robot_frame.mean_velocity(zf, Torques::Zero(), velocity, nullptr));
  // An estimator on them fuses the pose alone.
  EstimatorSettings s;
  s.kind = EstimatorKind::Ekf;
  EXPECT_FALSE(StateEstimator(s, paper).fuses_encoders());
  EXPECT_FALSE(StateEstimator(s, robot_frame).fuses_encoders());
}

// ---- Real time --------------------------------------------------------------------------------

// After construction and one update, 200 updates (encoders, delay 2, lost poses among them) make
// no call to operator new and none to malloc (Eigen's dynamic matrices allocate through malloc),
// through the nominal model and through the neural identifier.
TEST(StateEstimator, UpdateAllocatesNothing) {
  constexpr int kCounted = 200;
  plant::SensorSettings sensor;
  sensor.noise_std_position_m = 0.01;
  sensor.noise_std_heading_rad = 0.01;
  sensor.delay_samples = 2;
  sensor.encoders = {.enabled = true, .noise_std_radps = 0.05, .counts_per_revolution = 512};
  // The log, made before counting.
  const std::vector<Torques> torques = prbs_torques(kCounted + 1, 12);
  std::vector<plant::Measurement> measured;
  {
    plant::Robot robot(plant::Robot::Settings{});
    robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
    plant::PoseSensor pose_sensor(sensor);
    pose_sensor.reset(robot.state());
    for (int k = 0; k <= kCounted + 1; ++k) {
      measured.push_back(pose_sensor.measure(robot.state(), k == 0 ? 0.0 : kTs));
      if (k <= kCounted) robot.step(torques[k], kTs);
    }
  }
  measured[100].pose.setConstant(kNaN);
  measured[101].pose.setConstant(kNaN);

  NominalPredictor nominal = nominal_predictor();
  ident::PostureIdentifier neural(ident::IdentifierModel::untrained(
      ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 6, true, kTs, 5));
  for (anpc::control::Predictor* predictor : {static_cast<anpc::control::Predictor*>(&nominal),
                                              static_cast<anpc::control::Predictor*>(&neural)}) {
    SCOPED_TRACE(::testing::Message() << "state size " << predictor->state_size());
    StateEstimator estimator(EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{}),
                             *predictor);
    ASSERT_TRUE(estimator.fuses_encoders());
    estimator.reset(kStart);
    (void)estimator.update(measured[0], Torques::Zero());
    int bad = 0, lost = 0;
    long allocations = 0;
    {
      anpc_test::AllocationCounter counter;
      for (int k = 1; k <= kCounted; ++k) {
        const Status s = estimator.update(measured[k], torques[k - 1]);
        if (s == Status::InvalidInput) ++lost;
        if (s == Status::NonFinite) ++bad;
      }
      allocations = counter.count();
    }
    EXPECT_EQ(allocations, 0);
    EXPECT_EQ(lost, 2);
    EXPECT_EQ(bad, 0);
    EXPECT_TRUE(estimator.state().allFinite());
  }
}

// ---- Settings --------------------------------------------------------------------------------

// Every noise and uncertainty must be finite and >= 0: a negative (or NaN) one throws
// std::invalid_argument from validate() and from the constructor; so do a bad sample time,
// delay, encoder resolution and catalogue robot.
TEST(EstimatorSettings, BadSettingsThrow) {
  using Field = double EstimatorSettings::*;
  const Field fields[] = {&EstimatorSettings::pose_std_position_m,
                          &EstimatorSettings::pose_std_heading_rad,
                          &EstimatorSettings::wheel_speed_std_radps,
                          &EstimatorSettings::process_linear_acceleration_std_mps2,
                          &EstimatorSettings::process_angular_acceleration_std_radps2,
                          &EstimatorSettings::process_position_std_m,
                          &EstimatorSettings::process_heading_std_rad,
                          &EstimatorSettings::initial_position_std_m,
                          &EstimatorSettings::initial_heading_std_rad};
  NominalPredictor predictor = nominal_predictor();
  EXPECT_NO_THROW(EstimatorSettings{}.validate());
  for (std::size_t i = 0; i < std::size(fields); ++i) {
    for (const double bad : {-0.01, kNaN}) {
      SCOPED_TRACE(::testing::Message() << "field " << i << " value " << bad);
      EstimatorSettings s;
      s.kind = EstimatorKind::Ekf;
      s.*fields[i] = bad;
      EXPECT_THROW(s.validate(), std::invalid_argument);
      EXPECT_THROW(StateEstimator(s, predictor), std::invalid_argument);
    }
  }
  const auto throws = [&](auto edit) {
    EstimatorSettings s;
    edit(s);
    EXPECT_THROW(s.validate(), std::invalid_argument);
    EXPECT_THROW(StateEstimator(s, predictor), std::invalid_argument);
  };
  throws([](EstimatorSettings& s) { s.sample_time_s = 0.0; });
  throws([](EstimatorSettings& s) { s.delay_samples = -1; });
  throws([](EstimatorSettings& s) { s.counts_per_revolution = -1; });
  throws([](EstimatorSettings& s) { s.nominal.mass_kg = -1.0; });
}

// from_sensor picks the EKF exactly when the pose is not ideal (noisy, late or lossy; encoders
// alone do not need it) and copies the sensor's noise, delay and encoder resolution.
TEST(EstimatorSettings, FromSensorPicksTheEkfExactlyWhenThePoseIsNotIdeal) {
  const plant::Parameters nominal{.mass_kg = 0.9};
  const auto kind_of = [&](const plant::SensorSettings& s) {
    return EstimatorSettings::from_sensor(s, 0.25, nominal).kind;
  };
  plant::SensorSettings ideal;
  EXPECT_EQ(kind_of(ideal), EstimatorKind::None);
  plant::SensorSettings encoders_only;
  encoders_only.encoders = {.enabled = true, .noise_std_radps = 0.1, .counts_per_revolution = 64};
  EXPECT_EQ(kind_of(encoders_only), EstimatorKind::None);
  const auto edited = [](auto edit) {
    plant::SensorSettings s;
    edit(s);
    return s;
  };
  EXPECT_EQ(kind_of(edited([](auto& s) { s.noise_std_position_m = 0.01; })), EstimatorKind::Ekf);
  EXPECT_EQ(kind_of(edited([](auto& s) { s.noise_std_heading_rad = 0.01; })), EstimatorKind::Ekf);
  EXPECT_EQ(kind_of(edited([](auto& s) { s.delay_samples = 1; })), EstimatorKind::Ekf);
  EXPECT_EQ(kind_of(edited([](auto& s) { s.dropout_probability = 0.1; })), EstimatorKind::Ekf);

  const plant::SensorSettings sensor{
      .noise_std_position_m = 0.02,
      .noise_std_heading_rad = 0.03,
      .delay_samples = 3,
      .encoders = {.enabled = true, .noise_std_radps = 0.4, .counts_per_revolution = 256}};
  const EstimatorSettings s = EstimatorSettings::from_sensor(sensor, 0.25, nominal);
  EXPECT_EQ(s.kind, EstimatorKind::Ekf);
  EXPECT_EQ(s.sample_time_s, 0.25);
  EXPECT_EQ(s.delay_samples, 3);
  EXPECT_EQ(s.pose_std_position_m, 0.02);
  EXPECT_EQ(s.pose_std_heading_rad, 0.03);
  EXPECT_EQ(s.wheel_speed_std_radps, 0.4);
  EXPECT_EQ(s.counts_per_revolution, 256);
  EXPECT_EQ(s.nominal, nominal);
  EXPECT_NO_THROW(s.validate());
}

// The kinds' names round-trip, and an unknown name is none of them.
TEST(EstimatorSettings, KindNamesRoundTrip) {
  for (const EstimatorKind kind : {EstimatorKind::None, EstimatorKind::Ekf}) {
    EXPECT_EQ(anpc::estimation::estimator_kind_from_string(anpc::estimation::to_string(kind)),
              kind);
  }
  EXPECT_FALSE(anpc::estimation::estimator_kind_from_string("kalman").has_value());
}

}  // namespace

namespace {

// The identifier's state records the torques applied over the last sample (tau(k-1)); they are
// known inputs, so the filter's process noise must not reach them and no pose may "correct"
// them: with a delay, a corrected record made the identifier's forward prediction oscillate
// (docs/robustness.md). After every update, the record is the torque applied, exactly.
TEST(StateEstimator, TheRecordedTorquesAreTheAppliedOnes) {
  plant::SensorSettings sensor;
  sensor.noise_std_position_m = 0.01;
  sensor.noise_std_heading_rad = 0.02;
  sensor.delay_samples = 1;
  ident::PostureIdentifier neural(
      anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 4));
  const auto [first, count] = neural.torque_entries();
  ASSERT_EQ(count, 2);
  StateEstimator estimator(EstimatorSettings::from_sensor(sensor, kTs, plant::Parameters{}),
                           neural);
  estimator.reset(kStart);
  plant::Robot robot(plant::Robot::Settings{});
  robot.reset({kStart.x(), kStart.y(), kStart.z(), 0.0, 0.0});
  plant::PoseSensor pose_sensor(sensor);
  pose_sensor.reset(robot.state());
  const std::vector<Torques> torques = prbs_torques(40, 4);
  Torques last = Torques::Zero();
  for (int k = 0; k < 40; ++k) {
    (void)estimator.update(pose_sensor.measure(robot.state(), kTs), last);
    if (k > 0) {
      EXPECT_EQ(estimator.state().segment(first, count), last) << "sample " << k;
      // Nor is the record uncertain in the filter.
      EXPECT_EQ(estimator.covariance().middleRows(first, count).cwiseAbs().maxCoeff(), 0.0);
    }
    last = robot.step(torques[static_cast<std::size_t>(k)], kTs);
  }
  // The nominal model records no torques.
  EXPECT_EQ(nominal_predictor().torque_entries().second, 0);
}

}  // namespace
