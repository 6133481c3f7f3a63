#pragma once
// The identification figures: the PRBS excitation (the paper's fig. 7) and the identifier's fit
// in series-parallel (fig. 8) and parallel mode (fig. 9).

#include <string>
#include <vector>

#include "anpc/core/types.hpp"
#include "anpc/ident/data.hpp"
#include "anpc/ident/metrics.hpp"
#include "plot/gnuplot.hpp"

namespace anpc::plot {

/// One entry per sample k, as identification.csv has them: the pose at t(k+1) and the torques
/// held over the sample that ended there.
struct IdentificationCurves {
  std::string set;  ///< "training" or "validation"
  std::vector<double> t_s;
  std::vector<Torques> excitation, torque;  ///< PRBS part, applied (tau_R, tau_L) [N m]
  std::vector<Pose> measured, series_parallel, parallel;
};

/// The curves of a data set and the identifier's predictions on it.
[[nodiscard]] IdentificationCurves identification_curves(const std::string& set,
                                                         const ident::IdentificationData& data,
                                                         const ident::Predictions& predictions);

/// Figs. 7, 8 and 9 over the first `samples` samples.
[[nodiscard]] std::vector<Figure> identification_figures(const IdentificationCurves& curves,
                                                         int samples = ident::kPaperWindow);

}  // namespace anpc::plot
