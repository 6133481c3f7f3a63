// Sweep of the classical baselines' gains at the paper's Ts = 0.5 s with the paper's disturbance,
// on two circles (not one of the paper's trajectories), each from an initial offset. Prints a
// Markdown table per controller, best first, and the chosen setting (docs/baselines.md).
//
// Score: the larger of the two circles' largest position error after the 10 s transient, at the
// samples or between them (the plant's internal steps), so that ripple between samples counts.
// Runs with a velocity reversal after the transient are rejected.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "anpc/control/baselines/kanayama.hpp"
#include "anpc/control/baselines/linear_mpc.hpp"
#include "anpc/sim/closed_loop.hpp"

namespace {

using namespace anpc;

struct Row {
  std::string setting;
  double score_m = 0.0;
  double rms_position_m = 0.0;   // worst of the two circles
  double effort = 0.0;           // sum of the two circles
  double total_variation = 0.0;  // sum of the two circles
  int reversals = 0;
};

struct Case {
  trajectory::Circle circle;
  sim::ClosedLoopSettings loop;
};

std::vector<Case> tuning_cases() {
  std::vector<Case> cases;
  const Pose offset(-0.1, 0.1, 0.2);  // behind, outside and turned: every error channel excited
  for (const auto& [radius, period] : {std::pair{1.0, 60.0}, std::pair{0.5, 20.0}}) {
    trajectory::CircleSettings cs;
    cs.radius_m = radius;
    cs.period_s = period;
    Case c{trajectory::Circle(cs), {}};
    c.loop.sample_time_s = 0.5;
    c.loop.duration_s = 60.0;
    c.loop.transient_s = 10.0;
    c.loop.robot.disturbance = plant::Disturbance::paper();
    const Pose start = c.circle.pose(0.0);
    c.loop.initial_pose = start + Pose(offset.x(), -offset.y(), offset.z());
    cases.push_back(c);
  }
  return cases;
}

Row evaluate(const std::string& setting, control::Controller& controller,
             const std::vector<Case>& cases) {
  Row row{setting};
  for (const Case& c : cases) {
    const sim::Metrics m = sim::run_closed_loop(c.loop, c.circle, controller).metrics;
    if (m.lost) {  // a setting that loses the robot is the worst, whatever it did before
      row.score_m = row.rms_position_m = std::numeric_limits<double>::infinity();
      continue;
    }
    row.score_m = std::max({row.score_m, m.max_position_error_at_samples_after_transient_m,
                            m.max_position_error_between_samples_m});
    row.rms_position_m = std::max(row.rms_position_m, m.rms_after_transient.head<2>().norm());
    row.effort += m.control_effort;
    row.total_variation += m.torque_total_variation;
    row.reversals += m.velocity_reversals_after_transient;
  }
  return row;
}

void print_table(const char* title, std::vector<Row> rows) {
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    if ((a.reversals == 0) != (b.reversals == 0)) return a.reversals == 0;
    return a.score_m < b.score_m;
  });
  std::printf("\n### %s\n\n", title);
  std::printf(
      "| setting | max pos. error [mm] | rms pos. error [mm] | effort [N^2 m^2] | "
      "total variation [N m] | reversals |\n| --- | --- | --- | --- | --- | --- |\n");
  for (const Row& r : rows) {
    std::printf("| %s | %.2f | %.2f | %.4f | %.3f | %d |\n", r.setting.c_str(), 1e3 * r.score_m,
                1e3 * r.rms_position_m, r.effort, r.total_variation, r.reversals);
  }
  std::printf("\nbest: %s\n", rows.front().setting.c_str());
}

// The paper's two cases at Ts = 0.5 s with its disturbance, every baseline at its defaults.
void print_paper_cases() {
  const trajectory::Lemniscate lemniscate;
  const trajectory::Square square;
  std::printf("\n### Paper cases (Ts 0.5 s, paper disturbance, defaults)\n\n");
  std::printf(
      "| case | controller | mse (x, y, theta) | rms after 10 s (x, y, theta) | "
      "max after 10 s (x, y, theta) | max pos. error at / between samples [mm] | "
      "effort [N^2 m^2] | total variation [N m] | max torque [N m] | reversals |\n"
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  control::Kanayama kanayama;
  control::LinearMpc mpc;
  control::LinearMpc kinematic({}, control::LinearMpcSettings::kinematic());
  control::LinearMpcSettings short_settings;
  short_settings.horizon = 5;
  control::LinearMpc mpc5({}, short_settings);
  std::pair<const char*, control::Controller*> controllers[] = {
      {"kanayama", &kanayama},
      {"linear_mpc N 10", &mpc},
      {"linear_mpc N 5", &mpc5},
      {"linear_mpc kinematic N 10", &kinematic}};
  for (int which = 0; which < 2; ++which) {
    sim::ClosedLoopSettings s;
    s.sample_time_s = 0.5;
    s.duration_s = which == 0 ? 50.0 : 80.0;
    s.transient_s = 10.0;
    s.initial_pose = which == 0 ? trajectory::Lemniscate::paper_initial_pose()
                                : trajectory::Square::paper_initial_pose();
    s.robot.disturbance = plant::Disturbance::paper();
    const trajectory::Trajectory& reference =
        which == 0 ? static_cast<const trajectory::Trajectory&>(lemniscate) : square;
    for (const auto& [label, controller] : controllers) {
      const sim::Metrics m = sim::run_closed_loop(s, reference, *controller).metrics;
      std::printf(
          "| %s | %s | (%.5f, %.5f, %.5f) | (%.4f, %.4f, %.4f) | (%.4f, %.4f, %.4f) | %.1f / %.1f "
          "| %.4f | %.3f | %.3f | %d |\n",
          reference.name().c_str(), label, m.mse.x(), m.mse.y(), m.mse.z(),
          m.rms_after_transient.x(), m.rms_after_transient.y(), m.rms_after_transient.z(),
          m.max_abs_error_after_transient.x(), m.max_abs_error_after_transient.y(),
          m.max_abs_error_after_transient.z(),
          1e3 * m.max_position_error_at_samples_after_transient_m,
          1e3 * m.max_position_error_between_samples_m, m.control_effort, m.torque_total_variation,
          m.max_abs_torque.maxCoeff(), m.velocity_reversals_after_transient);
    }
  }
}

}  // namespace

int main() {
  const std::vector<Case> cases = tuning_cases();
  char label[160];

  std::vector<Row> kanayama;
  for (double kx : {0.5, 1.0, 2.0}) {
    for (double ky : {16.0, 36.0, 64.0}) {
      for (double kth : {4.0, 8.0, 16.0}) {
        control::KanayamaSettings s;
        s.k_x_per_s = kx;
        s.k_y_per_m2 = ky;
        s.k_theta_per_m = kth;
        control::Kanayama controller({}, s);
        std::snprintf(label, sizeof label, "k_x %.1f, k_y %.0f, k_theta %.0f", kx, ky, kth);
        kanayama.push_back(evaluate(label, controller, cases));
      }
    }
  }
  print_table("Kanayama (velocity_loop_gain 1)", kanayama);

  std::vector<Row> augmented;
  for (double q_theta : {0.01, 0.03, 0.1}) {
    for (double q_velocity : {0.0, 0.1}) {
      for (double r : {0.1, 1.0, 10.0}) {
        control::LinearMpcSettings s;
        s.horizon = 10;
        s.pose_weight = {1.0, 1.0, q_theta};
        s.velocity_weight = {q_velocity, q_velocity};
        s.input_weight = {r, r};
        control::LinearMpc controller({}, s);
        std::snprintf(label, sizeof label, "N 10, Q (1, 1, %.2f, %.1f, %.1f), R %.1f", q_theta,
                      q_velocity, q_velocity, r);
        augmented.push_back(evaluate(label, controller, cases));
      }
    }
  }
  print_table("Linear MPC, velocity-augmented model (R on torques [1/(N m)^2])", augmented);

  std::vector<Row> kinematic;
  for (double q_theta : {0.01, 0.03, 0.1}) {
    for (double r : {0.01, 0.1, 1.0}) {
      control::LinearMpcSettings s = control::LinearMpcSettings::kinematic();
      s.horizon = 10;
      s.pose_weight = {1.0, 1.0, q_theta};
      s.input_weight = {r, r};
      control::LinearMpc controller({}, s);
      std::snprintf(label, sizeof label, "N 10, Q (1, 1, %.2f), R %.2f", q_theta, r);
      kinematic.push_back(evaluate(label, controller, cases));
    }
  }
  print_table("Linear MPC, kinematic model (R on velocities [s^2/m^2, s^2/rad^2])", kinematic);

  std::vector<Row> horizons;
  for (int n : {1, 2, 5, 10, 20}) {
    control::LinearMpcSettings s;
    s.horizon = n;
    control::LinearMpc controller({}, s);
    std::snprintf(label, sizeof label, "augmented defaults, N %d", n);
    horizons.push_back(evaluate(label, controller, cases));
  }
  print_table("Horizon of the augmented model at its default weights", horizons);

  print_paper_cases();
  return 0;
}
