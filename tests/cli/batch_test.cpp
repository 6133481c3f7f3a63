// The pieces `sweep` and `reproduce` are made of: the identifier and the feedforward they train
// with a progress bar are those `track` trains; parallel_for runs every index once and passes on a
// task's exception; base64 for the report's data: URIs; the CSV table reader.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "anpc/ident/metrics.hpp"
#include "anpc/recipe/run.hpp"
#include "anpc_test/cli_runner.hpp"
#include "io/error.hpp"
#include "io/table.hpp"
#include "report/html_report.hpp"
#include "tool/batch.hpp"
#include "tool/parallel.hpp"

namespace {
using namespace anpc;

TEST(Batch, TrainIdentifierWithProgressIsTheRecipesIdentifier) {
  sim::Scenario s = sim::paper_square();
  s.seed = 3;
  const recipe::IdentificationSets sets = recipe::identification_sets(s);
  int calls = 0;
  const auto model =
      recipe::train_identifier(s, sets, [&](const ident::TrainingProgress&) { ++calls; });
  EXPECT_GT(calls, 0);
  const auto reference = recipe::train_identifier(s);
  const auto a = ident::predict(model, sets.validation);
  const auto b = ident::predict(reference, sets.validation);
  ASSERT_EQ(a.parallel.size(), b.parallel.size());
  for (std::size_t k = 0; k < a.parallel.size(); ++k) {
    ASSERT_EQ(a.parallel[k], b.parallel[k]) << k;
    ASSERT_EQ(a.series_parallel[k], b.series_parallel[k]) << k;
  }
}

TEST(Batch, TrainFeedforwardWithProgressIsTheRecipesFeedforward) {
  const sim::Scenario s = sim::paper_lemniscate();
  const auto identifier = recipe::train_identifier(s);
  int calls = 0;
  const auto model = recipe::train_feedforward(
      s, identifier, [&](const learning::FeedforwardTrainingProgress&) { ++calls; });
  EXPECT_GT(calls, 0);
  const auto reference = recipe::train_feedforward(s, identifier);
  EXPECT_EQ(model.network.parameters(), reference.network.parameters());
  EXPECT_EQ(model.scaling.input_offset, reference.scaling.input_offset);
  EXPECT_EQ(model.scaling.output_scale, reference.scaling.output_scale);
}

TEST(Batch, IdentifierKeyDependsOnTheRobotSeedAndPredictionStepOnly) {
  const recipe::ControllerSpec spec = recipe::tuned_controller();
  sim::Scenario a = sim::paper_lemniscate(), b = sim::paper_square();
  a.seed = b.seed = 1;
  EXPECT_EQ(tool::identifier_key(a, spec), tool::identifier_key(b, spec));
  b.seed = 2;
  EXPECT_NE(tool::identifier_key(a, spec), tool::identifier_key(b, spec));
  b = a;
  b.robot.parameters.mass_kg *= 2;
  EXPECT_NE(tool::identifier_key(a, spec), tool::identifier_key(b, spec));
  b = a;
  b.robot.drivetrain.right.coulomb_Nm = 1e-3;  // an identifier learns the plant as it is
  EXPECT_NE(tool::identifier_key(a, spec), tool::identifier_key(b, spec));
  // Two sample times on one prediction step (0.2 s) share the networks; two prediction steps at
  // one sample time do not.
  a.sample_time_s = 0.1;
  b = a;
  b.sample_time_s = 0.02;
  EXPECT_EQ(tool::identifier_key(a, spec), tool::identifier_key(b, spec));
  recipe::ControllerSpec coarse = spec;
  coarse.anpc.prediction_step_s = 0.5;
  EXPECT_NE(tool::identifier_key(a, spec), tool::identifier_key(a, coarse));
}

TEST(Parallel, EveryIndexRunsOnceOnAnyThreadCount) {
  for (unsigned threads : {1U, 2U, 7U}) {
    std::vector<std::atomic<int>> hits(53);
    tool::parallel_for(hits.size(), threads, [&](std::size_t i) { ++hits[i]; });
    for (const auto& h : hits) EXPECT_EQ(h.load(), 1) << threads;
  }
  tool::parallel_for(0, 4, [](std::size_t) { FAIL(); });
}

TEST(Parallel, ATaskExceptionReachesTheCaller) {
  EXPECT_THROW(tool::parallel_for(20, 3,
                                  [](std::size_t i) {
                                    if (i == 11) throw std::runtime_error("task 11");
                                  }),
               std::runtime_error);
}

TEST(Report, Base64OfKnownStrings) {
  EXPECT_EQ(report::base64(""), "");
  EXPECT_EQ(report::base64("f"), "Zg==");
  EXPECT_EQ(report::base64("fo"), "Zm8=");
  EXPECT_EQ(report::base64("foo"), "Zm9v");
  EXPECT_EQ(report::base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(report::base64(std::string("\xff\x00\x10", 3)), "/wAQ");
}

TEST(Table, ReadsNumbersAndTextAndNamesTheFileOnErrors) {
  anpc_test::TempDir dir;
  dir.write("ok.csv", "name,a,b\nx,1,2.5\ny,-3,1e-3\n");
  const auto t = io::Table::read(dir / "ok.csv");
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.numbers("a"), (std::vector<double>{1, -3}));
  EXPECT_EQ(t.numbers("b"), (std::vector<double>{2.5, 1e-3}));
  EXPECT_EQ(t.text("name"), (std::vector<std::string>{"x", "y"}));
  EXPECT_THROW((void)t.numbers("name"), io::InputError);
  EXPECT_THROW((void)t.numbers("c"), io::InputError);
  dir.write("short.csv", "a,b\n1\n");
  try {
    (void)io::Table::read(dir / "short.csv");
    FAIL();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)io::Table::read(dir / "none.csv"), io::InputError);
}

}  // namespace
