// The figures of a track run and the trajectory.csv they are redrawn from: the file round-trips
// every column trajectory_csv writes; an older file without the columns added since (reference
// velocity, motion limited, estimated pose) still reads, with defaults; a file without a
// required column fails naming it; the figures hold the quantities in the units their axes say;
// a path of any extent renders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

#include "anpc_test/cli_runner.hpp"
#include "anpc_test/eigen_assert.hpp"
#include "io/error.hpp"
#include "plot/gnuplot.hpp"
#include "plot/track_figures.hpp"
#include "tool/metrics_json.hpp"

namespace {
using anpc::Pose;
using anpc::Status;
using anpc::Torques;
using anpc::sim::SampleRecord;
using anpc_test::TempDir;

// Samples in which every field has its own value, so that a column read into the wrong field
// shows.
std::vector<SampleRecord> distinct_samples(std::size_t n) {
  std::vector<SampleRecord> samples(n);
  for (std::size_t k = 0; k < n; ++k) {
    SampleRecord& r = samples[k];
    const double i = static_cast<double>(k);
    r.t_s = 0.1 * i;
    r.reference = Pose(1.0 + i, 2.0 + i, 3.0 + i);
    r.reference_velocity = Eigen::Vector2d(0.25 + i, -0.5 - i);
    r.state.x_m = 4.0 + i;
    r.state.y_m = 5.0 + i;
    r.state.theta_rad = 6.0 + i;
    r.state.v_mps = 0.125 + i;
    r.state.omega_radps = -0.75 - i;
    r.measured = Pose(7.0 + i, 8.0 + i, 9.0 + i);
    r.estimated = Pose(10.0 + i, 11.0 + i, 12.0 + i);
    r.tau = Torques(0.01 + i, -0.02 - i);
    r.tau_ref = Torques(0.03 + i, -0.04 - i);
    r.tau_feedback = Torques(0.05 + i, -0.06 - i);
    r.error = Pose(0.001 * (i + 1), -0.002 * (i + 1), 0.03 * (i + 1));
    r.iterations = static_cast<int>(k) + 1;
    r.status = k % 2 == 0 ? Status::Ok : Status::MaxIterations;
    r.motion_limited = k % 3 == 1;
    r.compute_us = 12.5 + i;
    r.max_position_error_between_m = 0.004 + i;
  }
  return samples;
}

// The CSV text without the named columns (as an older version wrote it).
std::string without_columns(const std::string& csv, const std::set<std::string>& drop) {
  std::istringstream in(csv);
  std::string out, line;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::istringstream row(line);
    for (std::string f; std::getline(row, f, ',');) fields.push_back(f);
    if (keep.empty()) {
      for (const auto& name : fields) keep.push_back(drop.count(name) == 0);
    }
    std::string kept;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (!keep[i]) continue;
      kept += (kept.empty() ? "" : ",") + fields[i];
    }
    out += kept + "\n";
  }
  return out;
}

std::string header_of(const std::string& csv) { return csv.substr(0, csv.find('\n')); }

const anpc::plot::Figure& figure_named(const std::vector<anpc::plot::Figure>& figures,
                                       const std::string& name) {
  const auto it = std::find_if(figures.begin(), figures.end(),
                               [&](const anpc::plot::Figure& f) { return f.name == name; });
  if (it == figures.end()) throw std::runtime_error("no figure " + name);
  return *it;
}

const anpc::plot::Series& series_titled(const anpc::plot::Figure& f, const std::string& title) {
  const auto it = std::find_if(f.series.begin(), f.series.end(),
                               [&](const anpc::plot::Series& s) { return s.title == title; });
  if (it == f.series.end()) throw std::runtime_error("no series " + title + " in " + f.name);
  return *it;
}

TEST(TrajectoryCsv, WritesTheReferenceVelocityAfterOmegaAndMotionLimitedAfterStatus) {
  const std::string header = header_of(anpc::tool::trajectory_csv({}).str());
  EXPECT_NE(header.find(",v,omega,v_r,omega_r,tau_r,"), std::string::npos) << header;
  EXPECT_NE(header.find(",iterations,status,motion_limited,slip_speed,compute_us"),
            std::string::npos)
      << header;
  EXPECT_EQ(header.rfind("t,x_r,y_r,theta_r,x,y,theta,", 0), 0u) << header;
}

TEST(TrajectoryCsv, RoundTripsEveryColumn) {
  TempDir dir;
  const auto samples = distinct_samples(4);
  dir.write("trajectory.csv", anpc::tool::trajectory_csv(samples).str());
  const auto read = anpc::tool::read_trajectory_csv(dir / "trajectory.csv");
  ASSERT_EQ(read.size(), samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    SCOPED_TRACE("sample " + std::to_string(k));
    const SampleRecord &a = samples[k], &b = read[k];
    EXPECT_EQ(b.t_s, a.t_s);
    EXPECT_MATRIX_NEAR(b.reference, a.reference, 0.0);
    EXPECT_MATRIX_NEAR(b.reference_velocity, a.reference_velocity, 0.0);
    EXPECT_EQ(b.state.x_m, a.state.x_m);
    EXPECT_EQ(b.state.y_m, a.state.y_m);
    EXPECT_EQ(b.state.theta_rad, a.state.theta_rad);
    EXPECT_EQ(b.state.v_mps, a.state.v_mps);
    EXPECT_EQ(b.state.omega_radps, a.state.omega_radps);
    EXPECT_MATRIX_NEAR(b.measured, a.measured, 0.0);
    EXPECT_MATRIX_NEAR(b.estimated, a.estimated, 0.0);
    EXPECT_MATRIX_NEAR(b.tau, a.tau, 0.0);
    EXPECT_MATRIX_NEAR(b.tau_ref, a.tau_ref, 0.0);
    EXPECT_MATRIX_NEAR(b.tau_feedback, a.tau_feedback, 0.0);
    EXPECT_MATRIX_NEAR(b.error, a.error, 0.0);
    EXPECT_EQ(b.iterations, a.iterations);
    EXPECT_EQ(b.status, a.status);
    EXPECT_EQ(b.motion_limited, a.motion_limited);
    EXPECT_EQ(b.compute_us, a.compute_us);
    EXPECT_EQ(b.max_position_error_between_m, a.max_position_error_between_m);
  }
}

TEST(TrajectoryCsv, AnOlderFileWithoutTheOptionalColumnsReadsWithDefaults) {
  TempDir dir;
  const auto samples = distinct_samples(3);
  const std::string csv = anpc::tool::trajectory_csv(samples).str();
  // Before the reference velocity and motion_limited: the estimate is read.
  dir.write("before_velocity.csv", without_columns(csv, {"v_r", "omega_r", "motion_limited"}));
  // Older still, before the estimate: it is the measurement.
  dir.write("before_estimate.csv",
            without_columns(csv, {"v_r", "omega_r", "motion_limited", "x_estimated", "y_estimated",
                                  "theta_estimated"}));
  for (const std::string name : {"before_velocity.csv", "before_estimate.csv"}) {
    SCOPED_TRACE(name);
    ASSERT_EQ(header_of(anpc_test::read_text(dir / name)).find("v_r"), std::string::npos);
    const auto read = anpc::tool::read_trajectory_csv(dir / name);
    ASSERT_EQ(read.size(), samples.size());
    for (std::size_t k = 0; k < samples.size(); ++k) {
      EXPECT_MATRIX_NEAR(read[k].reference_velocity, Eigen::Vector2d::Zero(), 0.0);
      EXPECT_FALSE(read[k].motion_limited);
      EXPECT_MATRIX_NEAR(read[k].estimated,
                         name == "before_velocity.csv" ? samples[k].estimated : samples[k].measured,
                         0.0);
      // The columns it has are read as before.
      EXPECT_EQ(read[k].state.v_mps, samples[k].state.v_mps);
      EXPECT_EQ(read[k].status, samples[k].status);
      EXPECT_EQ(read[k].compute_us, samples[k].compute_us);
    }
  }
}

TEST(TrajectoryCsv, AFileWithoutARequiredColumnFailsNamingFileAndColumn) {
  TempDir dir;
  const std::string csv = anpc::tool::trajectory_csv(distinct_samples(2)).str();
  for (const std::string column : {"x", "omega", "tau_fb_l", "x_measured", "status"}) {
    SCOPED_TRACE(column);
    dir.write("trajectory.csv", without_columns(csv, {column}));
    try {
      (void)anpc::tool::read_trajectory_csv(dir / "trajectory.csv");
      ADD_FAILURE() << "read a file without " << column;
    } catch (const anpc::io::InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find((dir / "trajectory.csv").string()), std::string::npos) << message;
      EXPECT_NE(message.find("missing column '" + column + "'"), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  }
}

TEST(TrajectoryCsv, AMotionLimitedOtherThanZeroOrOneFails) {
  TempDir dir;
  std::string csv = anpc::tool::trajectory_csv(distinct_samples(1)).str();
  // The one row's motion_limited (0), slip_speed and compute_us are its last three fields.
  const std::size_t slip = csv.rfind(',', csv.size() - 2);
  const std::size_t last = csv.rfind(',', slip - 1);
  const std::size_t before = csv.rfind(',', last - 1);
  ASSERT_EQ(csv.substr(before, last - before), ",0");
  csv.replace(before, last - before, ",2");
  dir.write("trajectory.csv", csv);
  EXPECT_THROW((void)anpc::tool::read_trajectory_csv(dir / "trajectory.csv"), anpc::io::InputError);
}

TEST(TrackFigures, VelocitiesBesideTheReferenceInTwoPanelsWithUnits) {
  const auto samples = distinct_samples(5);
  const auto figures = anpc::plot::track_figures(samples, "test");
  const auto& f = figure_named(figures, "velocities");
  EXPECT_NE(f.y_label.find("[m/s]"), std::string::npos) << f.y_label;
  ASSERT_EQ(f.lower_panel_y_labels.size(), 1u);
  EXPECT_NE(f.lower_panel_y_labels[0].find("[rad/s]"), std::string::npos);
  EXPECT_EQ(f.x_label, "t [s]");
  const auto &v = series_titled(f, "actual v"), &v_r = series_titled(f, "desired v_r"),
             &w = series_titled(f, "actual ω"), &w_r = series_titled(f, "desired ω_r");
  EXPECT_EQ(v.panel, 0);
  EXPECT_EQ(v_r.panel, 0);
  EXPECT_EQ(w.panel, 1);
  EXPECT_EQ(w_r.panel, 1);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    for (const auto* s : {&v, &v_r, &w, &w_r}) EXPECT_EQ(s->x[k], samples[k].t_s);
    EXPECT_EQ(v.y[k], samples[k].state.v_mps);
    EXPECT_EQ(v_r.y[k], samples[k].reference_velocity.x());
    EXPECT_EQ(w.y[k], samples[k].state.omega_radps);
    EXPECT_EQ(w_r.y[k], samples[k].reference_velocity.y());
  }
  // The paper's five figures keep their places ahead of it (reproduce numbers them).
  ASSERT_GE(figures.size(), 6u);
  EXPECT_EQ(figures[4].name, "errors");
}

TEST(TrackFigures, PositionErrorsInMillimetresHeadingInRadiansOnItsOwnAxis) {
  const auto samples = distinct_samples(5);
  const auto figures = anpc::plot::track_figures(samples, "test");
  const auto& f = figure_named(figures, "errors");
  EXPECT_NE(f.y_label.find("[mm]"), std::string::npos) << f.y_label;
  ASSERT_EQ(f.lower_panel_y_labels.size(), 1u);
  EXPECT_NE(f.lower_panel_y_labels[0].find("[rad]"), std::string::npos);
  const auto &ex = series_titled(f, "e_x [mm]"), &ey = series_titled(f, "e_y [mm]"),
             &eth = series_titled(f, "e_θ [rad]");
  EXPECT_EQ(ex.panel, 0);
  EXPECT_EQ(ey.panel, 0);
  EXPECT_EQ(eth.panel, 1);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    EXPECT_DOUBLE_EQ(ex.y[k], 1000 * samples[k].error.x());
    EXPECT_DOUBLE_EQ(ey.y[k], 1000 * samples[k].error.y());
    EXPECT_EQ(eth.y[k], samples[k].error.z());
  }
}

// A number gnuplot wrote on an SVG, and where.
struct SvgLabel {
  double x_px, y_px;
  std::string anchor;  ///< "middle" for the x axis' tic labels, "end" for the y axis'
  std::string text;    ///< a power of ten's tspans joined: "-2x10" and "5" give "-2x105"
};

// Scanned by hand: std::regex trips GCC 12's -Wmaybe-uninitialized in its own headers.
std::vector<SvgLabel> svg_numbers(const std::string& svg) {
  const std::string opening = "<g transform=\"translate(";
  std::vector<SvgLabel> labels;
  for (std::size_t at = svg.find(opening); at != std::string::npos;
       at = svg.find(opening, at + 1)) {
    const std::size_t numbers = at + opening.size();
    const std::size_t close = svg.find(')', numbers);
    const std::size_t tag_end = svg.find('>', numbers);
    if (close == std::string::npos || tag_end == std::string::npos) break;
    const std::string tag = svg.substr(at, tag_end - at);
    const std::size_t anchor_at = tag.find("text-anchor=\"");
    const std::size_t text_at = svg.find("<text>", tag_end);
    const std::size_t text_end = svg.find("</text>", tag_end);
    if (anchor_at == std::string::npos || text_at == std::string::npos ||
        text_end == std::string::npos || text_at > text_end ||
        svg.find(opening, tag_end) < text_at) {
      continue;
    }
    const std::size_t anchor_from = anchor_at + 13;
    const std::string anchor = tag.substr(anchor_from, tag.find('"', anchor_from) - anchor_from);
    // The label's text without its tspan tags.
    std::string text;
    bool in_tag = false;
    for (std::size_t k = text_at + 6; k < text_end; ++k) {
      const char c = svg[k];
      if (c == '<') in_tag = true;
      if (!in_tag && c != '\n' && c != '\t' && c != ' ') text += c;
      if (c == '>') in_tag = false;
    }
    const bool is_number = !text.empty() &&
                           text.find_first_not_of("-0123456789.x") == std::string::npos &&
                           std::isdigit(static_cast<unsigned char>(text.back())) != 0;
    if (!is_number) continue;
    const std::string pair = svg.substr(numbers, close - numbers);
    const std::size_t comma = pair.find(',');
    labels.push_back(
        {std::stod(pair.substr(0, comma)), std::stod(pair.substr(comma + 1)), anchor, text});
  }
  return labels;
}

TEST(TrackFigures, ADivergedRunsFiguresRenderWithTicLabelsApart) {
  if (!anpc::plot::gnuplot_available()) GTEST_SKIP() << "no gnuplot with svg and pngcairo";
  // A robot that left the lemniscate and ran to 1e6 m along y, its x within 2 m.
  auto samples = distinct_samples(60);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double s = static_cast<double>(k) / 59.0;
    samples[k].reference = Pose(std::sin(6.28 * s), 0.5 * std::sin(12.56 * s), 0.0);
    samples[k].state.x_m = 2.0 * s;
    samples[k].state.y_m = -1e6 * s * s;
    samples[k].error = Pose(samples[k].reference.x() - samples[k].state.x_m,
                            samples[k].reference.y() - samples[k].state.y_m, 1.0);
  }
  TempDir dir;
  const auto names =
      anpc::plot::render_all(anpc::plot::track_figures(samples, "diverged"), dir.path());
  for (const auto& name : names) {
    for (const char* extension : {".svg", ".png"}) {
      const auto file = dir / (name + extension);
      ASSERT_TRUE(std::filesystem::exists(file)) << file;
      EXPECT_GT(std::filesystem::file_size(file), 1000u) << file;
    }
  }
  EXPECT_NE(std::find(names.begin(), names.end(), "velocities"), names.end());
  // The path's tic labels are short (1000000 is 1x10^6), a handful on each axis, and apart: a
  // label on the x axis, centred on its tic, is about 0.6 of the font's 12 px a character wide.
  std::vector<SvgLabel> x_tics, y_tics;
  for (const auto& label : svg_numbers(anpc_test::read_text(dir / "path.svg"))) {
    EXPECT_LE(label.text.size(), 8u) << label.text;
    (label.anchor == "middle" ? x_tics : y_tics).push_back(label);
  }
  ASSERT_GE(x_tics.size(), 2u);
  ASSERT_GE(y_tics.size(), 2u);
  EXPECT_LE(x_tics.size(), 8u);
  EXPECT_LE(y_tics.size(), 8u);
  std::sort(x_tics.begin(), x_tics.end(),
            [](const SvgLabel& a, const SvgLabel& b) { return a.x_px < b.x_px; });
  for (std::size_t i = 1; i < x_tics.size(); ++i) {
    const double half_widths_px =
        0.6 * 12 * static_cast<double>(x_tics[i - 1].text.size() + x_tics[i].text.size()) / 2;
    EXPECT_GT(x_tics[i].x_px - x_tics[i - 1].x_px, half_widths_px)
        << x_tics[i - 1].text << " and " << x_tics[i].text << " overlap";
  }
  std::sort(y_tics.begin(), y_tics.end(),
            [](const SvgLabel& a, const SvgLabel& b) { return a.y_px < b.y_px; });
  for (std::size_t i = 1; i < y_tics.size(); ++i) {
    EXPECT_GT(y_tics[i].y_px - y_tics[i - 1].y_px, 12.0)
        << y_tics[i - 1].text << " and " << y_tics[i].text << " overlap";
  }
}

}  // namespace
