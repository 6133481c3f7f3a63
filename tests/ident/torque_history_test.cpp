// The increment form's torque history: chosen from the data (one torque back for the catalogue
// robot, with or without pose noise; two for a motor lag, whose torque at the start of a sample
// still follows the command before the last), and a model with two torques back predicts the
// lagging robot's next five samples several times better than one with a single torque.
#include <gtest/gtest.h>

#include "anpc/ident/metrics.hpp"
#include "anpc/ident/torque_history.hpp"
#include "anpc/ident/training.hpp"

namespace {
using namespace anpc;
using namespace anpc::ident;

DataSettings data_settings(std::uint64_t seed, double lag_s, double noise_m = 0.0) {
  DataSettings s;
  s.samples = 1000;
  s.seed = seed;
  s.robot.drivetrain.actuator_time_constant_s = lag_s;
  s.sensor.noise_std_position_m = noise_m;
  s.sensor.noise_std_heading_rad = 2.0 * noise_m;
  return s;
}

TorqueHistoryChoice choice_for(const DataSettings& training) {
  DataSettings validation = training;
  validation.seed = validation_seed(training.seed);
  const auto form = ModelForm::Increment;
  const auto arc = IncrementCoordinates::Arc;
  return choose_torque_history(prepare(generate_data(training), form, arc),
                               prepare(generate_data(validation), form, arc));
}

TEST(TorqueHistory, OneTorqueBackForTheCatalogueRobot) {
  for (const std::uint64_t seed : {1, 7}) {
    const TorqueHistoryChoice c = choice_for(data_settings(seed, 0.0));
    EXPECT_EQ(c.torque_history, 1) << "seed " << seed;
    // The robot of eqs. 8-9 is linear in one torque back: the heading change is predicted to
    // rounding, the arc length to its disturbance-free curvature terms.
    EXPECT_LT(c.residual_rms[0].z(), 1e-6);
  }
}

TEST(TorqueHistory, PoseNoiseDoesNotAddTorques) {
  for (const double noise : {0.01, 0.02}) {
    for (const double lag : {0.0, 0.05}) {
      const TorqueHistoryChoice c = choice_for(data_settings(3, lag, noise));
      EXPECT_EQ(c.torque_history, 1) << "noise " << noise << " lag " << lag;
    }
  }
}

TEST(TorqueHistory, TwoTorquesBackForAMotorLag) {
  for (const double lag : {0.05, 0.1}) {
    for (const std::uint64_t seed : {1, 4}) {
      const TorqueHistoryChoice c = choice_for(data_settings(seed, lag));
      EXPECT_EQ(c.torque_history, 2) << "lag " << lag << " seed " << seed;
      // The second torque removes the heading change's residual and most of the arc length's.
      EXPECT_LT(c.residual_rms[1].z(), 1e-2 * c.residual_rms[0].z());
      EXPECT_LT(c.residual_rms[1].x(), 0.1 * c.residual_rms[0].x());
    }
  }
}

TEST(TorqueHistory, TooShortASetKeepsOneTorque) {
  DataSettings s = data_settings(1, 0.05);
  s.samples = 30;
  EXPECT_EQ(choice_for(s).torque_history, 1);
}

// The lagging robot's data, trained with each history: the 5-step validation error (what `anpc
// identify` prints) falls from 3.9 to 0.50 mm (seed 1) with the second torque.
TEST(TorqueHistory, TheSecondTorqueCutsTheLaggingRobotsFiveStepError) {
  const DataSettings training = data_settings(1, 0.05);
  DataSettings validation_settings = training;
  validation_settings.seed = validation_seed(training.seed);
  const IdentificationData data = generate_data(training);
  const IdentificationData validation = generate_data(validation_settings);
  TrainingSettings settings;
  const TrainingResult chosen = train(data, validation, settings);
  EXPECT_TRUE(chosen.torque_history_choice.has_value());
  EXPECT_EQ(chosen.model.torque_history, 2);
  settings.torque_history = 1;
  const TrainingResult one = train(data, validation, settings);
  EXPECT_FALSE(one.torque_history_choice.has_value());
  EXPECT_EQ(one.model.torque_history, 1);
  const double error_one = check_predictions(one.model, validation).rms_position_error_m;
  const double error_two = check_predictions(chosen.model, validation).rms_position_error_m;
  EXPECT_LT(error_two, 0.25 * error_one) << error_one << " m against " << error_two << " m";
  EXPECT_LT(error_two, 1e-3);
}

TEST(TorqueHistory, OutOfRangeSettingsAreRefused) {
  TrainingSettings s;
  s.torque_history = kMaxTorqueHistory + 1;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s.torque_history = -1;
  EXPECT_THROW(s.validate(), std::invalid_argument);
  IdentifierModel m = IdentifierModel::untrained(ModelForm::Increment, IncrementCoordinates::Arc, 4,
                                                 true, 0.5, 1, 2);
  EXPECT_NO_THROW(m.validate());
  m.torque_history = 1;  // the network has the inputs of two
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

}  // namespace
