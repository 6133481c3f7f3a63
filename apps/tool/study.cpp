#include "tool/study.hpp"

#include <fstream>
#include <iostream>

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/scenario_yaml.hpp"
#include "tool/common.hpp"
#include "tool/run_record.hpp"

namespace anpc::tool {

nlohmann::json read_record(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw io::InputError(file.string() + ": cannot be read");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError(file.string() + ": not JSON (" + e.what() + ")");
  }
}

void write_study(const std::filesystem::path& out, const Suite& suite,
                 const std::vector<StudyRow>& rows, nlohmann::json record, bool partial,
                 const StudyOutputs& o,
                 const std::function<void(const std::filesystem::path&)>& write_scenarios) {
  clear_outputs(out, {"study.csv", "run.json", "scenarios/*.yaml", "summary.csv", "summary.md",
                      "report.html", kFigureSvgs, kFigurePngs});
  io::make_output_dir(out);
  io::write_file_atomically(out / "study.csv", study_csv(rows));
  int lost = 0;
  for (const auto& r : rows) lost += r.lost() ? 1 : 0;
  record["runs"] = rows.size();
  record["lost"] = lost;
  io::make_output_dir(out / "scenarios");
  write_scenarios(out / "scenarios");
  std::string wrote = "study.csv,run.json,scenarios/";
  if (!partial) {
    const std::vector<SummaryRow> summary = summarise(suite, rows);
    io::write_file_atomically(out / "summary.csv", summary_csv(summary));
    const std::string md = summary_markdown(suite, summary);
    io::write_file_atomically(out / "summary.md", md);
    wrote += ",summary.csv,summary.md";
    std::vector<report::Figure> figures;
    if (o.plots) {
      const std::filesystem::path dir = out / "figures";
      io::make_output_dir(dir);
      const plot::BoxPlot box = study_box_plot(suite, rows);
      const plot::HeatMap heat = study_heat_map(suite, summary);
      plot::render(box, dir);
      plot::render(heat, dir);
      figures.push_back(
          {box.name, box.title + ": a box per controller", dir / (box.name + ".svg")});
      figures.push_back({heat.name, heat.title, dir / (heat.name + ".svg")});
      wrote += ",figures/";
    }
    if (o.report) {
      report::Document d;
      d.title = "anpc study: " + suite.name;
      d.setup = {
          {"runs", std::to_string(rows.size()) + " (" + std::to_string(suite.variations.size()) +
                       " scenarios x " + std::to_string(suite.controllers.size()) +
                       " controllers x " + std::to_string(suite.seeds.size()) + " seeds)"},
          {"lost runs", std::to_string(lost)},
          {"version", ANPC_VERSION}};
      d.tables.push_back(summary_table(summary));
      d.figures = figures;
      d.notes =
          "A lost run ranks last; the winner of each scenario (bold) has the fewest lost runs, "
          "then the smallest median, then the smallest 90th percentile.";
      io::write_file_atomically(out / "report.html", report::render_html(d));
      wrote += ",report.html";
    }
    std::cout << md;
  }
  write_json(out / "run.json", record);
  std::cout << "wrote " << out.string() << "/{" << wrote << "} (" << rows.size() << " runs; "
            << (lost == 0 ? std::string("every run tracked to its end")
                          : std::to_string(lost) + " of " + std::to_string(rows.size()) +
                                " runs lost the robot")
            << ")\n";
  if (lost > 0) {
    throw RunLost("study: " + std::to_string(lost) + " of " + std::to_string(rows.size()) +
                  " runs lost the robot (status lost in study.csv)");
  }
}

}  // namespace anpc::tool
