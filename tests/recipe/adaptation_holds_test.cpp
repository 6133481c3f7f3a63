// What a run does with its identifier's check. recipe::lift_adaptation_holds: the holds stay for
// a model that predicts better than standing still, even one that fails its check, and are lifted,
// with a warning, for one that does not. recipe::keep_speed_weights: the speed weights drop after
// the start for a model that predicts its speeds, and stay in full, with a warning, for one that
// errs by more than kSpeedWeightsDropBelow of the distance covered.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "anpc/recipe/run.hpp"

namespace {

using anpc::recipe::ControllerSpec;

anpc::ident::PredictionCheck check_of(double relative_error) {
  anpc::ident::PredictionCheck c;
  c.steps = 6;
  c.rms_displacement_m = 0.1;
  c.rms_position_error_m = relative_error * c.rms_displacement_m;
  return c;
}

TEST(AdaptationHolds, StayForAModelBetterThanStandingStill) {
  ControllerSpec spec = anpc::recipe::tuned_controller();
  ASSERT_TRUE(spec.adaptation.enabled);
  ASSERT_TRUE(spec.anpc.adapt_hold_at_limits);
  const double hold_error = spec.anpc.adapt_hold_error_m;
  ASSERT_TRUE(std::isfinite(hold_error));
  std::vector<std::string> warnings;
  // One that passes its check, and one that fails it (as the catalogue robot's friction
  // variation does, at 0.21) but predicts the motion better than no motion at all.
  for (double relative_error : {0.5 * anpc::ident::PredictionCheck::kUsable, 0.21, 0.99}) {
    anpc::recipe::lift_adaptation_holds(check_of(relative_error), spec, warnings);
    EXPECT_TRUE(spec.anpc.adapt_hold_at_limits) << relative_error;
    EXPECT_EQ(spec.anpc.adapt_hold_error_m, hold_error) << relative_error;
    EXPECT_TRUE(warnings.empty()) << relative_error;
  }
}

TEST(AdaptationHolds, AreLiftedWithAWarningForAModelNoBetterThanStandingStill) {
  ControllerSpec spec = anpc::recipe::tuned_controller();
  std::vector<std::string> warnings{"a warning of the start"};
  anpc::recipe::lift_adaptation_holds(check_of(1.3), spec, warnings);
  EXPECT_FALSE(spec.anpc.adapt_hold_at_limits);
  EXPECT_TRUE(std::isinf(spec.anpc.adapt_hold_error_m));
  ASSERT_EQ(warnings.size(), 2U);
  EXPECT_EQ(warnings[0], "a warning of the start");
  EXPECT_NE(warnings[1].find("no better than standing still (an error of 1.3 of the distance "
                             "covered, 6 samples ahead)"),
            std::string::npos)
      << warnings[1];
  EXPECT_NE(warnings[1].find("adapt_hold_at_limits, adapt_hold_error_m"), std::string::npos);
}

TEST(AdaptationHolds, AreLeftAloneWithoutAdaptationOrWithoutHolds) {
  ControllerSpec offline = anpc::recipe::tuned_controller();
  offline.adaptation.enabled = false;
  std::vector<std::string> warnings;
  anpc::recipe::lift_adaptation_holds(check_of(1.3), offline, warnings);
  EXPECT_TRUE(offline.anpc.adapt_hold_at_limits);
  EXPECT_TRUE(std::isfinite(offline.anpc.adapt_hold_error_m));

  ControllerSpec paper = anpc::recipe::paper_controller();
  paper.adaptation.enabled = true;
  ASSERT_FALSE(paper.anpc.adapt_hold_at_limits);
  ASSERT_TRUE(std::isinf(paper.anpc.adapt_hold_error_m));
  anpc::recipe::lift_adaptation_holds(check_of(1.3), paper, warnings);
  EXPECT_TRUE(warnings.empty()) << "nothing lifted, nothing said";
}

TEST(SpeedWeights, DropForAModelThatPredictsItsSpeeds) {
  ControllerSpec spec = anpc::recipe::tuned_controller();
  const double fraction = spec.anpc.speed_weight_after_start;
  ASSERT_LT(fraction, 1.0);
  std::vector<std::string> warnings;
  // The catalogue robot's model (about 1e-3) and the MuJoCo robots' (at most 0.011).
  for (double relative_error : {1e-3, 0.011, anpc::recipe::kSpeedWeightsDropBelow}) {
    anpc::recipe::keep_speed_weights(check_of(relative_error), spec, warnings);
    EXPECT_EQ(spec.anpc.speed_weight_after_start, fraction) << relative_error;
    EXPECT_TRUE(warnings.empty()) << relative_error;
  }
}

TEST(SpeedWeights, StayInFullWithAWarningForAPoorerModel) {
  // A model learnt from a Kanayama log (0.09) and the catalogue robot's friction variation (0.21).
  for (double relative_error : {0.09, 0.21}) {
    ControllerSpec spec = anpc::recipe::tuned_controller();
    std::vector<std::string> warnings;
    anpc::recipe::keep_speed_weights(check_of(relative_error), spec, warnings);
    EXPECT_EQ(spec.anpc.speed_weight_after_start, 1.0) << relative_error;
    ASSERT_EQ(warnings.size(), 1U);
    EXPECT_NE(warnings[0].find("6 samples ahead"), std::string::npos) << warnings[0];
    EXPECT_NE(warnings[0].find("speed_weight_after_start"), std::string::npos) << warnings[0];
  }
}

TEST(SpeedWeights, AreLeftAloneOnTheNominalModelOrWithoutThem) {
  std::vector<std::string> warnings;
  ControllerSpec nominal = anpc::recipe::tuned_controller();
  nominal.predictor = anpc::recipe::PredictorKind::Nominal;
  anpc::recipe::keep_speed_weights(check_of(0.5), nominal, warnings);
  EXPECT_LT(nominal.anpc.speed_weight_after_start, 1.0);
  ControllerSpec paper = anpc::recipe::paper_controller();  // no speed weights at all
  anpc::recipe::keep_speed_weights(check_of(0.5), paper, warnings);
  ControllerSpec baseline = anpc::recipe::tuned_controller();
  baseline.kind = anpc::recipe::ControllerKind::LinearMpc;
  anpc::recipe::keep_speed_weights(check_of(0.5), baseline, warnings);
  EXPECT_TRUE(warnings.empty()) << "nothing kept, nothing said";
}

}  // namespace
