// recipe::lift_adaptation_holds: the holds stay for a model that predicts better than standing
// still, even one that fails its check, and are lifted, with a warning, for one that does not.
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

}  // namespace
