// The control step allocates nothing: after set-up and a few warm-up steps, 10 000 steps of the
// closed loop (plant, reference window, controller with online adaptation) make no heap
// allocation, by operator new or by Eigen (anpc_test/allocation_counter.hpp sees both). Under
// AddressSanitizer the runs are shorter (see below).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>

#include <span>
#include <vector>

#include "anpc/control/nominal_predictor.hpp"
#include "anpc/control/predictive_controller.hpp"
#include "anpc/control/real_time_iteration.hpp"
#include "anpc/plant/robot.hpp"
#include "anpc/trajectory/trajectory.hpp"
#include "anpc_test/allocation_counter.hpp"
#include "predictive_support.hpp"

namespace {
using anpc::PlantState;
using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using namespace anpc::control;
namespace ident = anpc::ident;
namespace plant = anpc::plant;
namespace trajectory = anpc::trajectory;

struct Counts {
  long allocations = 0;
  int steps = 0;
  int bad_status = 0;  // NonFinite or InvalidInput
};

#if defined(__SANITIZE_ADDRESS__)
// Under AddressSanitizer (-O1, about 10x slower) the counts are the Release build's to make; here
// at most 2000 steps look for memory errors on the same paths.
constexpr int kMostCounted = 2000;
#else
constexpr int kMostCounted = 1 << 30;
#endif

// Runs `warm_up` steps, then counts the allocations of `counted` steps of the closed loop on the
// lemniscate (the paper's disturbance on; laps repeat) with the given controller.
// With `delay`, the controller is given the pose of that many samples before.
// (`c` is a PredictiveController or a RealTimeIteration.)
template <typename C>
Counts count_closed_loop(C& c, int counted, int warm_up = 5, int delay = 0) {
  counted = std::min(counted, kMostCounted);
  const double ts = c.context().sample_time_s;
  plant::Robot::Settings rs;
  rs.disturbance = plant::Disturbance::paper();
  plant::Robot robot(rs);
  const trajectory::Lemniscate reference;
  const Pose start = trajectory::Lemniscate::paper_initial_pose();
  robot.reset({start.x(), start.y(), start.z(), 0.0, 0.0});
  c.reset(start);
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1);
  ControlInput input;
  input.reference = window;
  ControlOutput output;
  Counts counts;
  std::array<Pose, 8> poses;  // the last poses, a ring
  poses.fill(start);
  Eigen::Vector2d wheel_angles = Eigen::Vector2d::Zero();
  const auto one_step = [&](int k) {
    const double t = k * ts;
    reference.sample_window(k, ts, window);
    input.t_s = t;
    const PlantState& state = robot.state();
    poses[static_cast<std::size_t>(k) % poses.size()] = state.pose();
    input.measured_pose = poses[static_cast<std::size_t>(std::max(k - delay, 0)) % poses.size()];
    // Encoders: the mean wheel speeds over the sample that ended.
    const Eigen::Vector2d angles(state.wheel_angle_right_rad, state.wheel_angle_left_rad);
    input.has_wheel_speeds = k > 0;
    input.wheel_speeds_radps = (angles - wheel_angles) / ts;
    wheel_angles = angles;
    const Status status = c.step(input, output);
    if (status == Status::NonFinite || status == Status::InvalidInput) ++counts.bad_status;
    input.last_applied = robot.step(output.tau, ts);
  };
  for (int k = 0; k < warm_up; ++k) one_step(k);
  {
    anpc_test::AllocationCounter counter;
    for (int k = warm_up; k < warm_up + counted; ++k) one_step(k);
    counts.allocations = counter.count();
  }
  counts.steps = counted;
  return counts;
}

PredictiveSettings settings_for(Optimizer o) {
  PredictiveSettings s = anpc_test::track_settings(anpc::sim::paper_lemniscate());
  s.optimizer = o;
  return s;
}
// The context `anpc track` gives it on the paper's lemniscate.
ControlContext context() { return anpc_test::track_context(anpc::sim::paper_lemniscate()); }
// The same behind the EKF with a pose `delay` samples late, at sample time `ts`.
ControlContext ekf_context(int delay, double position_std_m, double ts = 0.5) {
  ControlContext c = context();
  c.sample_time_s = c.estimator.sample_time_s = ts;
  c.estimator.kind = anpc::estimation::EstimatorKind::Ekf;
  c.estimator.delay_samples = delay;
  c.estimator.pose_std_position_m = position_std_m;
  c.estimator.pose_std_heading_rad = 2 * position_std_m;
  c.estimator.wheel_speed_std_radps = 0.05;
  return c;
}

class ControllerAllocation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // A small but real training (the allocation count does not depend on the model's quality).
    model_ = new ident::IdentifierModel(anpc_test::trained_identifier(400, 3));
  }
  static void TearDownTestSuite() {
    delete model_;
    model_ = nullptr;
  }
  static ident::IdentifierModel* model_;
};
ident::IdentifierModel* ControllerAllocation::model_ = nullptr;

TEST_F(ControllerAllocation, NeuralPredictorWithAdaptationAndGaussNewtonAllocatesNothing) {
  for (const auto method : {ident::AdaptationSettings::Method::RecursiveLeastSquares,
                            ident::AdaptationSettings::Method::Gradient}) {
    ident::AdaptationSettings adaptation;
    adaptation.enabled = true;
    adaptation.method = method;
    ident::PostureIdentifier predictor(*model_, adaptation);
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveController c(context(), settings_for(Optimizer::GaussNewton), predictor, ff);
    ASSERT_EQ(c.settings().horizon, 5);
    const int steps =
        method == ident::AdaptationSettings::Method::RecursiveLeastSquares ? 10000 : 1000;
    const Counts counts = count_closed_loop(c, steps);
    EXPECT_EQ(counts.allocations, 0);
    EXPECT_EQ(counts.bad_status, 0);
    EXPECT_EQ(predictor.last_status(), Status::Ok);
  }
}

TEST_F(ControllerAllocation, TheStateEstimatorAllocatesNothing) {
  // The EKF on the identifier's state and on the physics, compensating a delay of 2 samples
  // (its forward prediction runs every step) and fusing the encoders, with the identifier
  // adapting.
  ident::AdaptationSettings adaptation;
  adaptation.enabled = true;
  ident::PostureIdentifier neural(*model_, adaptation);
  NominalPredictor nominal({plant::Parameters{}, 0.5, 2});
  Predictor* predictors[] = {&neural, &nominal};
  for (Predictor* predictor : predictors) {
    SCOPED_TRACE(predictor == &neural ? "neural" : "nominal");
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveController c(ekf_context(2, 0.01), settings_for(Optimizer::GaussNewton), *predictor,
                           ff);
    const Counts counts = count_closed_loop(c, 2000, 5, c.context().estimator.delay_samples);
    EXPECT_EQ(counts.allocations, 0);
    EXPECT_EQ(counts.bad_status, 0);
  }
}

// Two torques back (a motor lag's identifier): the state carries one more torque, shifted by
// every step, through the horizon, the adaptation and the EKF a sample late.
TEST(ControllerAllocationTorqueHistory, AnIdentifierWithTwoTorquesBackAllocatesNothing) {
  const ident::IdentifierModel model = anpc_test::trained_identifier(400, 3, 2);
  ASSERT_EQ(model.torque_history, 2);
  ident::AdaptationSettings adaptation;
  adaptation.enabled = true;
  for (const int delay : {0, 1}) {
    SCOPED_TRACE(delay);
    ident::PostureIdentifier predictor(model, adaptation);
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveController c(delay == 0 ? context() : ekf_context(delay, 0.01),
                           settings_for(Optimizer::GaussNewton), predictor, ff);
    const Counts counts = count_closed_loop(c, 2000, 5, delay);
    EXPECT_EQ(counts.allocations, 0);
    EXPECT_EQ(counts.bad_status, 0);
  }
}

TEST_F(ControllerAllocation, NeuralPredictorWithEveryOptimiserAllocatesNothing) {
  for (const Optimizer o : {Optimizer::Paper, Optimizer::Gradient, Optimizer::GaussNewton}) {
    SCOPED_TRACE(to_string(o));
    ident::AdaptationSettings adaptation;
    adaptation.enabled = true;
    ident::PostureIdentifier predictor(*model_, adaptation);
    ZeroFeedforward ff;
    ControlContext limited = context();
    limited.limits.max_abs_right_Nm = 0.2;  // the projection path too
    limited.limits.max_abs_left_Nm = 0.2;
    PredictiveController c(limited, settings_for(o), predictor, ff);
    const Counts counts = count_closed_loop(c, 1000);
    EXPECT_EQ(counts.allocations, 0);
  }
}

TEST_F(ControllerAllocation, GaussNewtonWithAReusedHessianAllocatesNothing) {
  ident::AdaptationSettings adaptation;
  adaptation.enabled = true;
  ident::PostureIdentifier predictor(*model_, adaptation);
  ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
  // The adjoint's backward pass.
  PredictiveController c(context(), settings_for(Optimizer::GaussNewtonReusedHessian), predictor,
                         ff);
  const Counts counts = count_closed_loop(c, 500);
  EXPECT_EQ(counts.allocations, 0);
  EXPECT_EQ(counts.bad_status, 0);
}

TEST_F(ControllerAllocation, TheRealTimeIterationAllocatesNothing) {
  // The one-call step (prepare and feedback), behind the EKF too, and prepare() on its own.
  for (const bool ekf : {false, true}) {
    SCOPED_TRACE(ekf ? "ekf" : "no estimator");
    ident::AdaptationSettings adaptation;
    adaptation.enabled = true;
    ident::PostureIdentifier predictor(*model_, adaptation);
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    ControlContext c_ekf = context();
    if (ekf) c_ekf.estimator.kind = anpc::estimation::EstimatorKind::Ekf;
    RealTimeIteration c(c_ekf, settings_for(Optimizer::RealTimeIteration), predictor, ff);
    // From the first sample on: the first real-time step comes at the second.
    const Counts counts = count_closed_loop(c, 2000, 0);
    EXPECT_EQ(counts.allocations, 0);
    EXPECT_EQ(counts.bad_status, 0);
    std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1, Pose(0.1, 0.2, 0.3));
    ControlInput next;
    next.reference = window;
    anpc_test::AllocationCounter counter;
    EXPECT_EQ(c.prepare(next), Status::Ok);
    EXPECT_EQ(counter.count(), 0);
  }
}

TEST(ControllerAllocationNominal, EveryOptimiserAllocatesNothing) {
  for (const Optimizer o : {Optimizer::Paper, Optimizer::Gradient, Optimizer::GaussNewton,
                            Optimizer::RealTimeIteration}) {
    for (const bool limited : {false, true}) {
      SCOPED_TRACE(::testing::Message() << to_string(o) << (limited ? " limited" : ""));
      NominalPredictor predictor = anpc_test::nominal_predictor();
      ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
      ControlContext k = context();
      if (limited) k.limits.max_abs_left_Nm = 0.05;
      // 10 000 steps for the default optimiser, fewer for the others (the ASan build is slow).
      const bool full = o == Optimizer::GaussNewton && !limited;
      Counts counts;
      if (o == Optimizer::RealTimeIteration) {
        RealTimeIteration c(k, settings_for(o), predictor, ff);
        counts = count_closed_loop(c, 2000);
      } else {
        PredictiveController c(k, settings_for(o), predictor, ff);
        counts = count_closed_loop(c, full ? 10000 : 2000);
      }
      EXPECT_EQ(counts.allocations, 0);
      if (o != Optimizer::Paper) {
        EXPECT_EQ(counts.bad_status, 0);
      }
    }
  }
}

TEST(ControllerAllocationNominal, UnusableInputsAllocateNothing) {
  NominalPredictor predictor = anpc_test::nominal_predictor();
  ZeroFeedforward ff;
  PredictiveController c(context(), settings_for(Optimizer::GaussNewton), predictor, ff);
  std::vector<Pose> window(static_cast<std::size_t>(c.horizon()) + 1, Pose::Zero());
  c.reset(Pose::Zero());
  ControlInput input;
  input.reference = window;
  ControlOutput output;
  long allocations = 0;
  {
    anpc_test::AllocationCounter counter;
    input.measured_pose = Pose(std::nan(""), 0.0, 0.0);
    EXPECT_EQ(c.step(input, output), Status::InvalidInput);
    input.measured_pose = Pose::Zero();
    input.reference = std::span<const Pose>(window).first(2);
    EXPECT_EQ(c.step(input, output), Status::InvalidInput);
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0);
}

// At a control rate m times the prediction step's (the identifier's phases, the reference read
// every m samples, the warm start moved on by 1/m of a step), with no estimator and with the EKF
// on the nominal robot at the sample time behind a delay of 2 samples, fusing the encoders.
TEST_F(ControllerAllocation, APredictionStepOfSeveralSamplesAllocatesNothing) {
  for (const bool ekf : {false, true}) {
    SCOPED_TRACE(ekf ? "ekf" : "none");
    ident::AdaptationSettings adaptation;
    adaptation.enabled = true;
    ident::PostureIdentifier predictor(*model_, adaptation);  // its step: 0.5 s
    predictor.set_control_phases(5);
    ModelInverseFeedforward ff(plant::Parameters{}, 0.5);
    PredictiveSettings s = settings_for(Optimizer::GaussNewton);
    s.prediction_step_s = 0.5;
    ControlContext k = context();
    k.sample_time_s = k.estimator.sample_time_s = 0.1;
    if (ekf) k = ekf_context(2, 0.001, 0.1);
    PredictiveController c(k, s, predictor, ff);
    ASSERT_EQ(c.stride(), 5);
    const Counts counts = count_closed_loop(c, 5000, 5, ekf ? 2 : 0);
    EXPECT_EQ(counts.allocations, 0);
    EXPECT_EQ(counts.bad_status, 0);
  }
}

}  // namespace
