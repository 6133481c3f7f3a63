// report::render_html and result_json on rows built by hand: a run that lost the robot is a
// warning at the top of the page, naming why, and "lost at" in the table; a run that stopped
// more than a fifth of its steps on the iteration limit is a warning too; a clean run is neither.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "anpc/sim/closed_loop.hpp"
#include "report/html_report.hpp"
#include "tool/report_builder.hpp"

namespace {
using anpc::Status;
using anpc::report::Document;
using anpc::report::render_html;
using anpc::report::result_json;
using anpc::report::ResultRow;
using anpc::sim::LossReason;
using anpc::sim::TrackingLoss;

constexpr std::size_t kMaxIterations = static_cast<std::size_t>(Status::MaxIterations);

ResultRow clean_row(const std::string& scenario, int horizon) {
  ResultRow row;
  row.scenario = scenario;
  row.horizon = horizon;
  row.seed = 1;
  row.transient_s = 10.0;
  row.metrics.samples = 101;
  row.metrics.status_counts[static_cast<std::size_t>(Status::Ok)] = 101;
  row.metrics.mse = anpc::Pose(1e-3, 2e-3, 3e-2);
  return row;
}

ResultRow lost_row(const std::string& scenario, int horizon, const TrackingLoss& loss) {
  ResultRow row = clean_row(scenario, horizon);
  row.metrics.samples = static_cast<int>(loss.t_s / 0.5) + 1;
  row.metrics.status_counts = {};
  row.metrics.status_counts[static_cast<std::size_t>(Status::Ok)] = row.metrics.samples;
  row.metrics.lost = loss;
  return row;
}

Document document_of(std::vector<ResultRow> rows) {
  Document d;
  d.title = "honest failures";
  d.setup = {{"sample time", "0.5 s"}};
  d.results = std::move(rows);
  return d;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

// The results table's row of `scenario` (from its <tr> to its </tr>).
std::string table_row(const std::string& page, const std::string& scenario) {
  const std::size_t table = page.find("<table id=\"results\">");
  if (table == std::string::npos) return "";
  const std::size_t cell = page.find("<td class=\"text\">" + scenario + "</td>", table);
  if (cell == std::string::npos) return "";
  const std::size_t begin = page.rfind("<tr>", cell);
  return page.substr(begin, page.find("</tr>", cell) - begin);
}

const TrackingLoss kLoss{12.5, LossReason::PositionError, 1.23, 1.0};

TEST(HtmlReport, ALostRunIsAWarningAboveTheSetupThatSaysWhy) {
  const std::string page = render_html(document_of({lost_row("lemniscate", 5, kLoss)}));
  const std::size_t warning = page.find("<div class=\"warning\" id=\"lost-lemniscate-n5\">");
  ASSERT_NE(warning, std::string::npos) << page;
  const std::size_t setup = page.find("<h2>Setup</h2>");
  ASSERT_NE(setup, std::string::npos);
  EXPECT_LT(warning, setup);
  // The warning's text is what sim::describe says of the loss.
  const std::string reason = anpc::sim::describe(kLoss);
  EXPECT_EQ(reason, "the position error 1.23 m passed the bound of 1 m at t = 12.5 s");
  const std::size_t end = page.find("</div>", warning);
  EXPECT_NE(page.substr(warning, end - warning).find(reason), std::string::npos)
      << page.substr(warning, end - warning);
  EXPECT_EQ(count(page, "class=\"warning\""), 1u);
}

TEST(HtmlReport, EachLostRunHasItsOwnWarningAndTheReasonOfItsLoss) {
  const TrackingLoss estimate{3.0, LossReason::NonFiniteEstimate, 0.2, 1.0};
  const std::string page =
      render_html(document_of({lost_row("lemniscate", 1, kLoss), clean_row("lemniscate", 5),
                               lost_row("square", 5, estimate)}));
  EXPECT_NE(page.find("id=\"lost-lemniscate-n1\""), std::string::npos);
  EXPECT_NE(page.find("id=\"lost-square-n5\""), std::string::npos);
  EXPECT_EQ(page.find("id=\"lost-lemniscate-n5\""), std::string::npos);
  EXPECT_NE(page.find(anpc::sim::describe(estimate)), std::string::npos);
  EXPECT_EQ(count(page, "class=\"warning\""), 2u);
}

TEST(HtmlReport, ARunThatTrackedToItsEndHasNoWarning) {
  const std::string page = render_html(document_of({clean_row("lemniscate", 5)}));
  EXPECT_EQ(page.find("class=\"warning\""), std::string::npos);
  EXPECT_EQ(page.find("id=\"lost-"), std::string::npos);
  EXPECT_EQ(page.find("id=\"iterations-"), std::string::npos);
}

TEST(HtmlReport, MoreThanAFifthOfTheStepsOnTheIterationLimitIsAWarning) {
  ResultRow many = clean_row("lemniscate", 5);
  many.metrics.status_counts[static_cast<std::size_t>(Status::Ok)] = 79;
  many.metrics.status_counts[kMaxIterations] = 22;  // > 101 / 5
  ResultRow few = clean_row("square", 5);
  few.metrics.samples = 100;
  few.metrics.status_counts[static_cast<std::size_t>(Status::Ok)] = 80;
  few.metrics.status_counts[kMaxIterations] = 20;  // exactly a fifth: not more
  const std::string page = render_html(document_of({many, few}));
  const std::size_t warning = page.find("<div class=\"warning\" id=\"iterations-lemniscate-n5\">");
  ASSERT_NE(warning, std::string::npos) << page;
  EXPECT_LT(warning, page.find("<h2>Setup</h2>"));
  const std::size_t end = page.find("</div>", warning);
  const std::string text = page.substr(warning, end - warning);
  EXPECT_NE(text.find("22 of 101 steps"), std::string::npos) << text;
  EXPECT_NE(text.find("iteration limit"), std::string::npos) << text;
  EXPECT_EQ(page.find("id=\"iterations-square-n5\""), std::string::npos);
  // Neither run lost the robot.
  EXPECT_EQ(page.find("id=\"lost-"), std::string::npos);
  EXPECT_EQ(count(page, "class=\"warning\""), 1u);
}

TEST(HtmlReport, TheTableSaysLostAtOrOk) {
  const std::string page =
      render_html(document_of({lost_row("lemniscate", 5, kLoss), clean_row("square", 5)}));
  EXPECT_NE(page.find("<th class=\"text\">tracking</th>"), std::string::npos);
  const std::string lost = table_row(page, "lemniscate");
  ASSERT_FALSE(lost.empty()) << page;
  EXPECT_NE(lost.find("lost at 12.5 s"), std::string::npos) << lost;
  EXPECT_EQ(lost.find(">ok<"), std::string::npos) << lost;
  const std::string ok = table_row(page, "square");
  ASSERT_FALSE(ok.empty()) << page;
  EXPECT_NE(ok.find("<td class=\"text\">ok</td>"), std::string::npos) << ok;
  EXPECT_EQ(ok.find("lost at"), std::string::npos) << ok;
}

TEST(HtmlReport, ResultJsonRecordsWhenTheRobotWasLost) {
  const nlohmann::json lost = result_json(lost_row("lemniscate", 5, kLoss));
  ASSERT_TRUE(lost.contains("tracking_lost_at_s"));
  ASSERT_TRUE(lost["tracking_lost_at_s"].is_number());
  EXPECT_EQ(lost["tracking_lost_at_s"].get<double>(), 12.5);
  EXPECT_EQ(lost["samples"], 26);
  const nlohmann::json clean = result_json(clean_row("square", 5));
  ASSERT_TRUE(clean.contains("tracking_lost_at_s"));
  EXPECT_TRUE(clean["tracking_lost_at_s"].is_null());
  // The page's data blob carries the same records.
  const std::string page =
      render_html(document_of({lost_row("lemniscate", 5, kLoss), clean_row("square", 5)}));
  EXPECT_NE(page.find("\"tracking_lost_at_s\":12.5"), std::string::npos);
  EXPECT_NE(page.find("\"tracking_lost_at_s\":null"), std::string::npos);
}

}  // namespace

namespace {
// The setup's settings (the controller, the trajectory, the sensor) are a table of keys and
// values, not the record's JSON.
TEST(HtmlReport, TheSetupShowsSettingsAsATable) {
  const nlohmann::json record = {
      {"version", "1"},
      {"command", "track"},
      {"seed", 1},
      {"scenario",
       {{"name", "lemniscate"},
        {"sample_time_s", 0.5},
        {"trajectory", {{"kind", "lemniscate"}, {"period_s", 50}}},
        {"disturbance", {{"linear", {{{"kind", "sine"}, {"amplitude", 0.01}}}}}},
        {"sensor", {{"noise_std_position_m", 0.0}}}}},
      {"controller", {{"kind", "anpc"}, {"q", 100}, {"kanayama", {{"k_x", 10}}}}}};
  Document d;
  d.title = "setup";
  d.setup = anpc::tool::report_setup(record);
  const std::string page = render_html(d);
  const std::size_t from = page.find("<dl class=\"setup\">");
  const std::string setup = page.substr(from, page.find("</dl>", from) - from);
  EXPECT_EQ(setup.find('{'), std::string::npos) << setup;
  EXPECT_NE(setup.find("<td class=\"text\">q</td><td class=\"text\">100</td>"), std::string::npos)
      << setup;
  EXPECT_NE(setup.find("<td class=\"text\">kanayama.k_x</td><td class=\"text\">10</td>"),
            std::string::npos)
      << setup;
  EXPECT_NE(setup.find("<td class=\"text\">linear[0].kind</td><td class=\"text\">sine</td>"),
            std::string::npos)
      << setup;
  EXPECT_NE(setup.find("<td class=\"text\">period_s</td><td class=\"text\">50</td>"),
            std::string::npos)
      << setup;
}
}  // namespace
