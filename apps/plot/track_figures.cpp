#include "plot/track_figures.hpp"

#include "io/csv.hpp"

namespace anpc::plot {

std::vector<Figure> track_figures(const std::vector<sim::SampleRecord>& samples,
                                  const std::string& label) {
  std::vector<double> t, xr, yr, thr, x, y, th, tr, tl, lin, ang, ex_mm, ey_mm, eth, v, vr, w, wr;
  for (const auto& r : samples) {
    t.push_back(r.t_s);
    xr.push_back(r.reference.x());
    yr.push_back(r.reference.y());
    thr.push_back(r.reference.z());
    x.push_back(r.state.x_m);
    y.push_back(r.state.y_m);
    th.push_back(r.state.theta_rad);
    tr.push_back(r.tau.x());
    tl.push_back(r.tau.y());
    lin.push_back(r.tau.x() + r.tau.y());
    ang.push_back(r.tau.y() - r.tau.x());
    ex_mm.push_back(1000 * r.error.x());
    ey_mm.push_back(1000 * r.error.y());
    eth.push_back(r.error.z());
    v.push_back(r.state.v_mps);
    vr.push_back(r.reference_velocity.x());
    w.push_back(r.state.omega_radps);
    wr.push_back(r.reference_velocity.y());
  }
  std::vector<Figure> figures;
  figures.push_back({"path",
                     label + ": desired and actual path",
                     "x [m]",
                     "y [m]",
                     {{"desired", xr, yr, "lines", "2"}, {"actual", x, y, "lines", ""}},
                     true});
  figures.push_back({"orientation",
                     label + ": orientation",
                     "t [s]",
                     "θ [rad]",
                     {{"desired θ_r", t, thr, "lines", "2"}, {"actual θ", t, th, "lines", ""}}});
  figures.push_back({"wheel_torques",
                     label + ": wheel torques (held over each sample)",
                     "t [s]",
                     "torque [N m]",
                     {{"τ_R right", t, tr, "steps", ""}, {"τ_L left", t, tl, "steps", "2"}}});
  figures.push_back({"linear_angular_torques",
                     label + ": linear and angular torques",
                     "t [s]",
                     "torque [N m]",
                     {{"τ_R + τ_L (linear)", t, lin, "steps", ""},
                      {"τ_L − τ_R (angular)", t, ang, "steps", "2"}}});
  // Position errors in mm above, the heading error in rad below: on one axis the one would
  // flatten the other.
  figures.push_back({"errors",
                     label + ": pose errors q_r − q",
                     "t [s]",
                     "position error [mm]",
                     {{"e_x [mm]", t, ex_mm, "lines", "", 0},
                      {"e_y [mm]", t, ey_mm, "lines", "2", 0},
                      {"e_θ [rad]", t, eth, "lines", "", 1}},
                     false,
                     {"heading error e_θ [rad]"}});
  figures.push_back({"velocities",
                     label + ": linear and angular velocities",
                     "t [s]",
                     "v [m/s]",
                     {{"desired v_r", t, vr, "lines", "2", 0},
                      {"actual v", t, v, "lines", "", 0},
                      {"desired ω_r", t, wr, "lines", "2", 1},
                      {"actual ω", t, w, "lines", "", 1}},
                     false,
                     {"ω [rad/s]"}});
  return figures;
}

std::vector<std::string> render_all(const std::vector<Figure>& figures,
                                    const std::filesystem::path& dir) {
  io::make_output_dir(dir);
  std::vector<std::string> names;
  for (const auto& f : figures) {
    render(f, dir);
    names.push_back(f.name);
  }
  return names;
}

}  // namespace anpc::plot
