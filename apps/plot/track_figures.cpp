#include "plot/track_figures.hpp"

#include "io/csv.hpp"

namespace anpc::plot {

std::vector<Figure> track_figures(const std::vector<sim::SampleRecord>& samples,
                                  const std::string& label) {
  std::vector<double> t, xr, yr, thr, x, y, th, tr, tl, lin, ang, ex, ey, eth;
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
    ex.push_back(r.error.x());
    ey.push_back(r.error.y());
    eth.push_back(r.error.z());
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
  figures.push_back({"errors",
                     label + ": pose errors q_r − q",
                     "t [s]",
                     "error [m], [rad]",
                     {{"e_x [m]", t, ex, "lines", ""},
                      {"e_y [m]", t, ey, "lines", "2"},
                      {"e_θ [rad]", t, eth, "lines", "4"}}});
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
