#include "plot/identification_figures.hpp"

#include <algorithm>

namespace anpc::plot {

IdentificationCurves identification_curves(const std::string& set,
                                           const ident::IdentificationData& data,
                                           const ident::Predictions& predictions) {
  IdentificationCurves c;
  c.set = set;
  for (int k = 0; k < data.samples(); ++k) {
    const auto i = static_cast<std::size_t>(k);
    c.t_s.push_back(data.time_s[i + 1]);
    c.excitation.push_back(data.excitation[i]);
    c.torque.push_back(data.torque[i]);
    c.measured.push_back(data.measured[i + 1]);
    c.series_parallel.push_back(predictions.series_parallel[i]);
    c.parallel.push_back(predictions.parallel[i]);
  }
  return c;
}

namespace {

Figure fit_figure(const IdentificationCurves& c, std::size_t n, bool parallel) {
  const std::vector<Pose>& predicted = parallel ? c.parallel : c.series_parallel;
  const std::string mode = parallel ? "parallel" : "series-parallel";
  Figure f{
      std::string(parallel ? "fig09_identifier_parallel" : "fig08_identifier_series_parallel"),
      "Identifier in " + mode + " mode, " + c.set + " data (fig. " + (parallel ? "9" : "8") + ")",
      "t [s]",
      "x, y [m], θ [rad]",
      {}};
  const char* names[] = {"x", "y", "θ"};
  for (int axis = 0; axis < 3; ++axis) {
    Series plant{std::string("plant ") + names[axis], {}, {}, "lines", ""};
    Series model{std::string("identifier ") + names[axis], {}, {}, "lines", "2"};
    for (std::size_t k = 0; k < n; ++k) {
      plant.x.push_back(c.t_s[k]);
      plant.y.push_back(c.measured[k][axis]);
      model.x.push_back(c.t_s[k]);
      model.y.push_back(predicted[k][axis]);
    }
    f.series.push_back(std::move(plant));
    f.series.push_back(std::move(model));
  }
  return f;
}

}  // namespace

std::vector<Figure> identification_figures(const IdentificationCurves& c, int samples) {
  const std::size_t n = std::min(c.t_s.size(), static_cast<std::size_t>(std::max(samples, 0)));
  Figure prbs{"fig07_prbs_excitation",
              "PRBS excitation and applied wheel torques, " + c.set + " data (fig. 7)",
              "t [s]",
              "torque [N m]",
              {}};
  Series er{"PRBS τ_R", {}, {}, "steps", ""}, el{"PRBS τ_L", {}, {}, "steps", "2"};
  Series tr{"applied τ_R", {}, {}, "steps", "3"}, tl{"applied τ_L", {}, {}, "steps", "4"};
  for (std::size_t k = 0; k < n; ++k) {
    // The torque of sample k is held over [t(k), t(k+1)]: a step starting at t(k).
    const double start = c.t_s[k] - (k + 1 < c.t_s.size() ? c.t_s[k + 1] - c.t_s[k] : 0.0);
    for (auto* s : {&er, &el, &tr, &tl}) s->x.push_back(start);
    er.y.push_back(c.excitation[k].x());
    el.y.push_back(c.excitation[k].y());
    tr.y.push_back(c.torque[k].x());
    tl.y.push_back(c.torque[k].y());
  }
  prbs.series = {er, el, tr, tl};
  return {prbs, fit_figure(c, n, false), fit_figure(c, n, true)};
}

}  // namespace anpc::plot
