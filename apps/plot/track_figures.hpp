#pragma once
// The figures of one tracking run (the paper's figs. 11-16 for one case).

#include <filesystem>
#include <string>
#include <vector>

#include "anpc/sim/closed_loop.hpp"
#include "plot/gnuplot.hpp"

namespace anpc::plot {

/// Path, orientation, wheel torques, linear and angular torques, pose errors (position in mm,
/// heading in rad, in two panels), then linear and angular velocities beside the reference's (in
/// two panels). The first five are the paper's, in the order `reproduce` numbers them.
[[nodiscard]] std::vector<Figure> track_figures(const std::vector<sim::SampleRecord>& samples,
                                                const std::string& label);

/// Renders every figure into `dir` (created if needed); returns the file stems.
std::vector<std::string> render_all(const std::vector<Figure>& figures,
                                    const std::filesystem::path& dir);

}  // namespace anpc::plot
