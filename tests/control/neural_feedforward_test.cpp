// The feedforward neural controller's inference (section III.B): the real-time path (no
// allocation, finite outputs, windows reused only where they are the same), online adaptation,
// and measured comparisons of a trained model with zero torques and the model inverse.

#include "anpc/control/neural_feedforward.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "../ident/test_models.hpp"
#include "../learning/feedforward_models.hpp"
#include "anpc/ident/identifier.hpp"
#include "anpc/learning/feedforward_training.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "anpc_test/allocation_counter.hpp"

namespace {

using namespace anpc;
using control::FeedforwardInputs;
using control::FeedforwardModel;
using control::NeuralFeedforward;
using control::NeuralFeedforwardSettings;

using Trained = anpc_test::TrainedFeedforward;

// Open loop on `reference` from its pose and velocity at t = 0, no disturbance, tau = tau_ref(k)
// only: the RMS position error over `samples` and the torques applied.
struct OpenLoop {
  double rms_position_m = 0.0;
  std::vector<Torques> torques;
};
OpenLoop open_loop(const trajectory::Trajectory& reference, control::Feedforward& ff, int samples) {
  constexpr double ts = 0.5, h = 1e-4;
  plant::Robot robot(plant::Robot::Settings{});
  const Pose q0 = reference.pose(0.0), ahead = reference.pose(h), behind = reference.pose(-h);
  PlantState s0;
  s0.x_m = q0.x();
  s0.y_m = q0.y();
  s0.theta_rad = q0.z();
  s0.v_mps = (ahead - behind).head<2>().norm() / (2 * h);
  s0.omega_radps = (ahead.z() - behind.z()) / (2 * h);
  robot.reset(s0);
  ff.reset(q0);
  std::vector<Pose> window(10);
  std::vector<Torques> out(6);
  OpenLoop r;
  Torques last = Torques::Zero();
  for (int k = 0; k < samples; ++k) {
    reference.sample(k * ts, ts, window);
    control::ControlInput in;
    in.t_s = k * ts;
    in.measured_pose = robot.state().pose();
    in.reference = window;
    in.last_applied = last;
    ff.reference_torques(in, out);
    ff.adapt(in, out[0]);
    r.torques.push_back(out[0]);
    last = robot.step(out[0], ts);
    r.rms_position_m +=
        pose_error(reference.pose((k + 1) * ts), robot.state().pose()).head<2>().squaredNorm();
  }
  r.rms_position_m = std::sqrt(r.rms_position_m / samples);
  return r;
}

double rms(const std::vector<Torques>& a, const std::vector<Torques>* minus = nullptr) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sum += (minus ? Torques(a[i] - (*minus)[i]) : a[i]).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(a.size()));
}

// Not the paper's lemniscate: another size, centre and period (peak speed 0.2 m/s).
trajectory::Lemniscate test_lemniscate() {
  trajectory::LemniscateSettings s;
  s.center_x_m = 0.6;
  s.center_y_m = 0.1;
  s.amplitude_x_m = 0.6;
  s.amplitude_y_m = 0.8;
  s.period_s = 55.0;
  return trajectory::Lemniscate(s);
}

TEST_F(Trained, FeedforwardAloneKeepsTheRobotNearAnAcceleratingReference) {
  // On a reference of constant speed and curvature the steady-state torques are zero (the
  // plant has no friction), so zero torques are exact there; the feedforward shows itself on a
  // reference whose speed and turn rate change. 20 s open loop, the robot on the reference.
  const trajectory::Lemniscate reference = test_lemniscate();
  constexpr int kSamples = 40;
  control::ZeroFeedforward zero;
  control::ModelInverseFeedforward inverse(plant::Parameters{}, 0.5);
  NeuralFeedforwardSettings settings;
  settings.adapt = false;
  NeuralFeedforward neural(result_->model, nullptr, settings);
  const OpenLoop z = open_loop(reference, zero, kSamples);
  const OpenLoop m = open_loop(reference, inverse, kSamples);
  const OpenLoop n = open_loop(reference, neural, kSamples);
  const double difference = rms(n.torques, &m.torques), size = rms(m.torques);
  std::cout << "open loop, 20 s: RMS position error zero " << z.rms_position_m
            << " m, model inverse " << m.rms_position_m << " m, neural " << n.rms_position_m
            << " m; RMS tau_ref model inverse " << size << " N m, neural " << rms(n.torques)
            << " N m, their difference " << difference << " N m\n";
  // Measured: zero 2.29 m, model inverse 0.061 m, neural 0.27 m.
  EXPECT_LT(n.rms_position_m, 0.25 * z.rms_position_m);
  // The neural tau_ref inverts the identifier, not the plant: it differs from the model
  // inverse's by 36 % RMS on this reference (measured) and is 24 % smaller.
  EXPECT_LT(difference, 0.5 * size);
  EXPECT_NEAR(rms(n.torques), size, 0.35 * size);
}

TEST_F(Trained, SteadyCircleNeedsAboutZeroTorque) {
  trajectory::CircleSettings s;
  s.radius_m = 0.7;
  s.period_s = 30.0;  // 0.15 m/s, 0.21 rad/s
  const trajectory::Circle circle(s);
  NeuralFeedforwardSettings settings;
  settings.adapt = false;
  NeuralFeedforward neural(result_->model, nullptr, settings);
  control::ModelInverseFeedforward inverse(plant::Parameters{}, 0.5);
  const OpenLoop n = open_loop(circle, neural, 40);
  const OpenLoop m = open_loop(circle, inverse, 40);
  std::cout << "steady circle: RMS tau_ref neural " << rms(n.torques) << " N m, model inverse "
            << rms(m.torques) << " N m\n";
  // A turn at this rate needs 0.1 N m of torque difference to start; holding it needs none.
  EXPECT_LT(rms(n.torques), 2e-3);
}

TEST(NeuralFeedforward, RejectsBadSettings) {
  NeuralFeedforwardSettings n;
  n.adaptation_gain = 2.0;
  EXPECT_THROW(n.validate(), std::invalid_argument);
}

// ---- The real-time path ----------------------------------------------------------------------

class RealTime : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto s = anpc_test::small_feedforward_settings(FeedforwardInputs::Increment);
    const auto data = learning::generate_feedforward_references(s, 0.5, 17);
    model_ = anpc_test::random_feedforward(data, s, false);
    trajectory::Lemniscate lemniscate;
    window_.resize(10);
    lemniscate.sample(3.0, 0.5, window_);
  }
  control::ControlInput input() const {
    control::ControlInput in;
    in.t_s = 3.0;
    in.measured_pose = window_[0] + Pose(0.01, -0.02, 0.05);
    in.reference = window_;
    in.last_applied = Torques(0.01, -0.02);
    return in;
  }
  FeedforwardModel model_;
  std::vector<Pose> window_;
  ident::PostureIdentifier identifier_{
      anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 3)};
};

TEST_F(RealTime, AllocatesNothing) {
  for (const auto present : {control::PresentState::Reference, control::PresentState::Measured}) {
    NeuralFeedforwardSettings s;
    s.present = present;
    s.adapt = true;
    NeuralFeedforward ff(model_, &identifier_, s);
    ff.reset(window_[0]);
    identifier_.reset(window_[0]);
    const control::ControlInput in = input();
    std::vector<Torques> out(8);
    long allocations = 0;
    for (int k = 0; k < 5; ++k) {
      anpc_test::AllocationCounter counter;
      ff.reference_torques(in, out);
      ff.adapt(in, out[0]);
      allocations += counter.count();
    }
    EXPECT_EQ(allocations, 0) << to_string(present);
    EXPECT_GT(ff.adaptation_steps(), 0);
    for (const auto& t : out) EXPECT_TRUE(t.allFinite());
  }
}

TEST_F(RealTime, FillsEverySampleAndHoldsPastTheWindow) {
  NeuralFeedforward ff(model_, nullptr);
  ff.reset(window_[0]);
  std::vector<Torques> out(12, Torques::Constant(7.0));  // 12 > window size - 2
  ff.reference_torques(input(), out);
  for (std::size_t n = 0; n < out.size(); ++n) {
    EXPECT_TRUE(out[n].allFinite()) << n;
    EXPECT_LT(out[n].cwiseAbs().maxCoeff(), 1.0) << n;
  }
  for (std::size_t n = window_.size() - 2; n < out.size(); ++n) EXPECT_EQ(out[n], out[n - 1]);
  // Reference mode: the same window and history give the same torques, whatever is measured.
  control::ControlInput other = input();
  other.measured_pose += Pose(0.3, 0.3, 1.0);
  other.last_applied = Torques(0.5, 0.5);
  std::vector<Torques> again(12);
  ff.reference_torques(other, again);
  EXPECT_EQ(out, again);
}

// The window's later samples reuse the increments the sample before encoded: each must be the
// network's answer to feedforward_input of its own four poses, to the last bit.
TEST_F(RealTime, LaterSamplesAreTheirOwnInputsForwardPass) {
  NeuralFeedforward ff(model_, nullptr);
  ff.reset(window_[0]);
  std::vector<Torques> out(8);
  ff.reference_torques(input(), out);
  const auto& sc = model_.scaling;
  Eigen::VectorXd x(control::kFeedforwardInputs), hidden(model_.network.hidden()), o(2);
  for (std::size_t n = 1; n < out.size(); ++n) {
    control::feedforward_input(model_.inputs, window_[n - 1], window_[n], window_[n + 1],
                               window_[n + 2], out[n - 1], x);
    x = (x - sc.input_offset).cwiseQuotient(sc.input_scale);
    model_.network.forward(x, hidden, o);
    const Torques expected = sc.output_offset + sc.output_scale.cwiseProduct(o.head<2>());
    EXPECT_EQ(out[n], expected) << n;
  }
}

// Along consecutive windows the later samples come from the last call (the window shifted by
// one sample, the weights unchanged). Each call must equal what a twin computes sample by
// sample: the twin asks for one sample more every other call, so that it never reuses (a
// sample's torque does not depend on how many follow it). Both present-state modes, with and
// without adaptation (which changes the weights every sample), three sizes, a jump of the
// window and a window one pose short (the last sample held); the reusing calls allocate nothing.
TEST_F(RealTime, ConsecutiveWindowsReuseOnlyWhatIsTheSame) {
  const trajectory::Lemniscate lemniscate;
  constexpr long kCalls = 40;
  for (const auto present : {control::PresentState::Reference, control::PresentState::Measured}) {
    for (const bool adapt : {false, true}) {
      for (const std::size_t samples : {3u, 7u, 12u}) {
        NeuralFeedforwardSettings s;
        s.present = present;
        s.adapt = adapt;
        NeuralFeedforward ff(model_, &identifier_, s), twin(model_, &identifier_, s);
        ff.reset(lemniscate.pose(0.0));
        twin.reset(lemniscate.pose(0.0));
        identifier_.reset(lemniscate.pose(0.0));
        std::vector<Pose> window(samples + 2), twin_window(samples + 3);
        std::vector<Torques> out(samples), twin_out(samples + 1);
        long allocations = 0;
        for (long k = 0; k < kCalls; ++k) {
          const long first = k < 15 ? k : k + 3;  // one jump of three samples
          lemniscate.sample_window(first, 0.5, twin_window);
          std::copy_n(twin_window.begin(), window.size(), window.begin());
          control::ControlInput in;
          in.t_s = static_cast<double>(first) * 0.5;
          in.measured_pose = window[0] + Pose(0.01, -0.01, 0.02);
          in.last_applied = Torques(0.01 * static_cast<double>(k % 3), -0.02);
          in.reference = std::span<const Pose>(window).first(k == 25 ? samples + 1 : samples + 2);
          {
            anpc_test::AllocationCounter counter;
            ff.reference_torques(in, out);
            allocations += counter.count();
          }
          control::ControlInput twin_in = in;
          twin_in.reference = twin_window;
          twin.reference_torques(
              twin_in, std::span<Torques>(twin_out).first(k % 2 == 0 ? samples : samples + 1));
          const std::string where = std::string(to_string(present)) + ", adapt " +
                                    std::to_string(adapt) + ", " + std::to_string(samples) +
                                    " samples, k " + std::to_string(k);
          const std::size_t held = k == 25 ? samples - 1 : samples;  // held from here on
          for (std::size_t n = 0; n < samples; ++n) {
            ASSERT_EQ(out[n], twin_out[n < held ? n : held - 1]) << where << ", n " << n;
          }
          ff.adapt(in, out[0]);
          twin.adapt(in, out[0]);
          identifier_.observe(in.measured_pose, out[0]);
        }
        EXPECT_EQ(allocations, 0);
        EXPECT_EQ(twin.reused_windows(), 0);
        if (adapt) {
          // A window is reused only after a sample that did not change the weights.
          EXPECT_GT(ff.adaptation_steps(), kCalls / 2);
          EXPECT_LE(ff.reused_windows(), kCalls - ff.adaptation_steps());
        } else {
          // All but the first, the jump, the short window and the one after it.
          EXPECT_EQ(ff.reused_windows(), kCalls - 4);
        }
      }
    }
  }
}

TEST_F(RealTime, NonFiniteInputsGiveFiniteTorques) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto present : {control::PresentState::Reference, control::PresentState::Measured}) {
    NeuralFeedforwardSettings s;
    s.present = present;
    NeuralFeedforward ff(model_, &identifier_, s);
    ff.reset(window_[0]);
    for (int c = 0; c < 4; ++c) {
      control::ControlInput in = input();
      std::vector<Pose> window = window_;
      if (c == 0) in.measured_pose.x() = nan;
      if (c == 1) in.last_applied.y() = nan;
      if (c == 2) window[3].z() = nan;
      if (c == 3) window[0].x() = std::numeric_limits<double>::infinity();
      in.reference = window;
      std::vector<Torques> out(8);
      ff.reference_torques(in, out);
      for (const auto& t : out) EXPECT_TRUE(t.allFinite()) << "case " << c;
      ff.adapt(in, out[0]);
      EXPECT_TRUE(ff.model().network.parameters().allFinite()) << "case " << c;
      // And the next sample, with good inputs again, is finite too.
      ff.reference_torques(input(), out);
      for (const auto& t : out) EXPECT_TRUE(t.allFinite()) << "case " << c;
    }
  }
}

}  // namespace
