#pragma once
// Reference trajectories (eqs. 77-79, docs/paper-notes.md sec. 2). Each gives the reference pose at
// any time, with a continuous (unwrapped) heading, and the next samples of it.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "anpc/core/types.hpp"

namespace anpc::trajectory {

class Trajectory {
 public:
  virtual ~Trajectory() = default;
  /// Reference pose q_r(t) = (x_r, y_r, theta_r); theta_r is continuous in t.
  [[nodiscard]] virtual Pose pose(double t_s) const = 0;
  /// The natural length of the trajectory (one lap) [s].
  [[nodiscard]] virtual double lap_s() const = 0;
  [[nodiscard]] virtual std::string name() const = 0;

  /// out[i] = pose(t0 + i * ts) for i = 0 .. out.size() - 1.
  void sample(double t0_s, double ts_s, std::span<Pose> out) const;
  /// out[i] = pose((first + i) * ts): the window of sample `first` on the grid t_j = j ts, so
  /// that the windows of consecutive samples share their poses to the last bit (a controller
  /// can reuse what it computed for them; t0 + i ts of `sample` rounds differently).
  void sample_window(long first, double ts_s, std::span<Pose> out) const;
};

/// A smooth periodic curve given by its position and velocity; the heading atan2(y_dot, x_dot)
/// is unwrapped with a table over one period built at construction.
class PeriodicCurve : public Trajectory {
 public:
  [[nodiscard]] Pose pose(double t_s) const final;
  [[nodiscard]] double lap_s() const final { return period_s_; }
  [[nodiscard]] virtual Eigen::Vector2d position(double t_s) const = 0;
  [[nodiscard]] virtual Eigen::Vector2d velocity(double t_s) const = 0;

 protected:
  explicit PeriodicCurve(double period_s) : period_s_(period_s) {}
  /// Derived constructors call this once their parameters are set.
  void build_heading_table();

 private:
  double period_s_;
  std::vector<double> heading_table_;  // unwrapped heading over one period
  double winding_rad_ = 0.0;           // heading gained per period
};

/// Lemniscate of eqs. 77-78: x = cx + ax sin(2 pi t / P), y = cy + ay sin(4 pi t / P).
struct LemniscateSettings {
  double center_x_m = 0.75, center_y_m = 0.0;
  double amplitude_x_m = 0.75, amplitude_y_m = 1.0;
  double period_s = 50.0;
};

class Lemniscate final : public PeriodicCurve {
 public:
  using Settings = LemniscateSettings;
  explicit Lemniscate(Settings s = {});
  [[nodiscard]] Eigen::Vector2d position(double t_s) const override;
  [[nodiscard]] Eigen::Vector2d velocity(double t_s) const override;
  [[nodiscard]] std::string name() const override { return "lemniscate"; }
  /// The paper's initial posture for this case: (0.75, -0.25, pi/2).
  [[nodiscard]] static Pose paper_initial_pose() { return {0.75, -0.25, std::numbers::pi / 2}; }

 private:
  Settings s_;
};

/// Circle, counter-clockwise, starting at angle `phase_rad` on the circle.
struct CircleSettings {
  double center_x_m = 0.0, center_y_m = 0.0;
  double radius_m = 1.0;
  double period_s = 60.0;
  double phase_rad = -std::numbers::pi / 2;  // start at the bottom, heading +x
};

class Circle final : public PeriodicCurve {
 public:
  using Settings = CircleSettings;
  explicit Circle(Settings s = {});
  [[nodiscard]] Eigen::Vector2d position(double t_s) const override;
  [[nodiscard]] Eigen::Vector2d velocity(double t_s) const override;
  [[nodiscard]] std::string name() const override { return "circle"; }

 private:
  Settings s_;
};

/// Square of case study 2: corners (x0, y0) -> (x0 + a, y0) -> (x0 + a, y0 + a) -> (x0, y0 + a),
/// at constant speed; the heading is constant on a side and steps by +pi/2 at each corner.
struct SquareSettings {
  double origin_x_m = 0.0, origin_y_m = 0.0;
  double side_m = 1.0;
  double speed_mps = 0.05;
};

class Square final : public Trajectory {
 public:
  using Settings = SquareSettings;
  explicit Square(Settings s = {});
  [[nodiscard]] Pose pose(double t_s) const override;
  [[nodiscard]] double lap_s() const override { return 4.0 * s_.side_m / s_.speed_mps; }
  [[nodiscard]] std::string name() const override { return "square"; }
  /// Default initial posture for this case: (0, -0.1, 0).
  [[nodiscard]] static Pose paper_initial_pose() { return {0.0, -0.1, 0.0}; }

 private:
  Settings s_;
};

/// Straight line from a start point along a heading at constant speed.
struct LineSettings {
  double start_x_m = 0.0, start_y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.1;
  double length_m = 5.0;  ///< defines lap_s = length / speed; the line goes on beyond it
};

class Line final : public Trajectory {
 public:
  using Settings = LineSettings;
  explicit Line(Settings s = {});
  [[nodiscard]] Pose pose(double t_s) const override;
  [[nodiscard]] double lap_s() const override { return s_.length_m / s_.speed_mps; }
  [[nodiscard]] std::string name() const override { return "line"; }

 private:
  Settings s_;
};

/// A trajectory given by samples (t, x, y[, theta]), linearly interpolated; held at its ends.
/// Without theta, the heading is the direction of the path (central differences), unwrapped.
class Sampled final : public Trajectory {
 public:
  /// Throws std::invalid_argument (naming the row) when times are not strictly increasing, a
  /// value is not finite, the sizes differ, or there are fewer than two samples.
  Sampled(std::vector<double> t_s, std::vector<double> x_m, std::vector<double> y_m,
          std::vector<double> theta_rad = {}, std::string name = "file");
  [[nodiscard]] Pose pose(double t_s) const override;
  [[nodiscard]] double lap_s() const override { return t_.back() - t_.front(); }
  [[nodiscard]] std::string name() const override { return name_; }

 private:
  std::vector<double> t_, x_, y_, theta_;
  std::string name_;
};

}  // namespace anpc::trajectory
