#include "tool/report_builder.hpp"

#include <algorithm>
#include <cstdio>

#include "tool/metrics_json.hpp"

#include "io/csv.hpp"
#include "io/error.hpp"
#include "io/scenario_yaml.hpp"
#include "plot/track_figures.hpp"
#include "report/mujoco_frames.hpp"
#include "tool/paper_figures.hpp"
#include "tool/parallel.hpp"

namespace anpc::tool {

namespace {
// One line of JSON with a space after each separator, so that a browser can wrap it.
std::string compact(const nlohmann::json& j) {
  if (j.is_null()) return "–";
  std::string text = j.dump();
  // (separator, where the space goes in it)
  for (const auto& [separator, offset] : {std::pair{",\"", 1}, {"\":", 2}, {",{", 1}, {",[", 1}}) {
    for (std::size_t at = text.find(separator); at != std::string::npos;
         at = text.find(separator, at + 2)) {
      text.insert(at + static_cast<std::size_t>(offset), " ");
    }
  }
  return text;
}

// The leaves of a JSON object as "key\tvalue" lines, keys as dotted paths (kanayama.k_x,
// linear[0].kind) and lists of numbers on one line: the report draws them as a table.
void settings_rows(const nlohmann::json& j, const std::string& path, std::string& out) {
  const bool numbers = j.is_array() && std::all_of(j.begin(), j.end(), [](const auto& e) {
                         return e.is_number() || e.is_null();
                       });
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      settings_rows(value, path.empty() ? key : path + "." + key, out);
    }
  } else if (j.is_array() && !numbers) {
    if (j.empty()) out += path + "\tnone\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      settings_rows(j[i], path + "[" + std::to_string(i) + "]", out);
    }
  } else {
    out += path + "\t" + (j.is_string() ? j.get<std::string>() : compact(j)) + "\n";
  }
}

std::string settings_table(const nlohmann::json& j) {
  if (j.is_null()) return "–";
  if (!j.is_object() && !j.is_array()) return j.is_string() ? j.get<std::string>() : compact(j);
  std::string out;
  settings_rows(j, "", out);
  return out.empty() ? "none" : out;
}
}  // namespace

std::vector<std::pair<std::string, std::string>> report_setup(const nlohmann::json& record) {
  std::vector<std::pair<std::string, std::string>> setup;
  setup.emplace_back("tool", "anpc " + record.value("version", std::string("?")));
  std::string command = "anpc " + record.value("command", std::string());
  if (record.contains("arguments")) {
    command.clear();
    command = "anpc";
    for (const auto& a : record["arguments"]) command += " " + a.get<std::string>();
  }
  setup.emplace_back("command", command);
  setup.emplace_back("seed", compact(record.value("seed", nlohmann::json())));
  if (record.contains("scenario")) {
    const nlohmann::json& s = record["scenario"];
    setup.emplace_back("scenario", s.value("name", std::string("?")));
    if (s.contains("plant")) {
      const auto& p = s["plant"];
      setup.emplace_back(
          "plant",
          "differential-drive robot, m = " + compact(p.value("mass_kg", nlohmann::json())) +
              " kg, I = " + compact(p.value("inertia_kgm2", nlohmann::json())) +
              " kg m², axle L = " + compact(p.value("axle_length_m", nlohmann::json())) +
              " m, wheel radius r = " + compact(p.value("wheel_radius_m", nlohmann::json())) +
              " m");
    }
    setup.emplace_back("sampling",
                       "Ts = " + compact(s.value("sample_time_s", nlohmann::json())) + " s, run " +
                           compact(s.value("duration_s", nlohmann::json())) + " s, transient " +
                           compact(s.value("transient_s", nlohmann::json())) + " s");
    setup.emplace_back("trajectory", settings_table(s.value("trajectory", nlohmann::json())));
    setup.emplace_back("disturbance", settings_table(s.value("disturbance", nlohmann::json())));
    setup.emplace_back("sensor", settings_table(s.value("sensor", nlohmann::json())));
  }
  if (record.contains("controller")) {
    const auto& c = record["controller"];
    const std::string feedforward = c.value("feedforward", std::string());
    if (c.value("predictor", std::string()) == "neural" || feedforward == "neural") {
      setup.emplace_back("networks",
                         "posture identifier (recurrent network, increment form, "
                         "docs/identification.md) trained on PRBS data of the robot without the "
                         "disturbance; feedforward: " +
                             (feedforward == "neural"
                                  ? std::string("MLP of eqs. 23-33 (8-11-2) trained through the "
                                                "identifier (docs/feedforward.md)")
                                  : feedforward));
    }
    setup.emplace_back("controller", settings_table(c));
  }
  return setup;
}

report::ResultRow result_row(const std::string& scenario, int horizon, std::uint64_t seed,
                             double transient_s, const sim::Metrics& metrics,
                             const nlohmann::json& settings) {
  report::ResultRow row;
  row.scenario = scenario;
  row.horizon = horizon;
  row.seed = seed;
  row.transient_s = transient_s;
  row.metrics = metrics;
  row.settings = settings;
  if (settings.value("kind", std::string("anpc")) == "anpc")
    row.paper_mse = paper_mse(scenario, horizon);
  return row;
}

report::Animation animation_of(const std::string& id, const std::string& title,
                               const std::vector<sim::SampleRecord>& samples,
                               const nlohmann::json& scenario_json) {
  report::Animation a;
  a.id = id;
  a.title = title;
  a.samples = samples;
  if (scenario_json.contains("plant")) {
    a.axle_length_m = scenario_json["plant"].value("axle_length_m", a.axle_length_m);
    a.wheel_radius_m = scenario_json["plant"].value("wheel_radius_m", a.wheel_radius_m);
  }
  return a;
}

std::vector<std::string> render_parallel(const std::vector<plot::Figure>& figures,
                                         const std::filesystem::path& dir) {
  io::make_output_dir(dir);
  parallel_for(figures.size(), worker_count(),
               [&](std::size_t i) { plot::render(figures[i], dir); });
  std::vector<std::string> names;
  for (const auto& f : figures) names.push_back(f.name);
  return names;
}

namespace {
// The pictures an earlier drawing left in the folder, which the new report would not show.
void remove_mujoco_frames(const std::filesystem::path& figures_dir) {
  std::error_code ec;
  std::vector<std::filesystem::path> old;
  for (const auto& entry : std::filesystem::directory_iterator(figures_dir, ec)) {
    const std::string file = entry.path().filename().string();
    if (file.starts_with("mujoco_frame_") && file.ends_with(".png")) old.push_back(entry.path());
  }
  for (const auto& path : old) std::filesystem::remove(path, ec);
}
}  // namespace

std::optional<report::FrameStrip> write_mujoco_frames(const std::filesystem::path& figures_dir,
                                                      const std::vector<sim::SampleRecord>& samples,
                                                      const plant::MujocoSettings& robot_file) {
  namespace fs = std::filesystem;
  remove_mujoco_frames(figures_dir);
  std::vector<report::Frame> frames;
  try {
    frames = report::render_mujoco_frames(robot_file, samples);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "warning: no MuJoCo frames: %s\n", e.what());
    return std::nullopt;
  }
  if (frames.empty()) return std::nullopt;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    char file[48];
    std::snprintf(file, sizeof file, "mujoco_frame_%02zu.png", k);
    io::write_file_atomically(figures_dir / file, frames[k].png);
  }
  report::FrameStrip strip;
  strip.id = "mujoco";
  strip.caption = "The robot of " + fs::path(robot_file.model_file).filename().string() +
                  " in MuJoCo at evenly spaced times, placed at the run's pose and drawn by "
                  "MuJoCo's renderer (figures/mujoco_frame_*.png): grey the reference path, blue "
                  "the path so far, green the reference point then; +x to the right, +y up";
  strip.after_figure = "path";
  strip.frames = std::move(frames);
  return strip;
}

plant::EngineSettings engine_of_record(const nlohmann::json& record) {
  const nlohmann::json plant =
      record.value("scenario", nlohmann::json::object()).value("plant", nlohmann::json::object());
  plant::EngineSettings engine;
  if (plant.value("engine", std::string("catalogue")) != "mujoco") return engine;
  engine.engine = plant::Engine::Mujoco;
  engine.mujoco =
      io::read_mujoco_robot(plant.value("model", std::string()), "run.json: plant.model");
  engine.mujoco.body = plant.value("body", engine.mujoco.body);
  engine.mujoco.right_joint = plant.value("right_joint", engine.mujoco.right_joint);
  engine.mujoco.left_joint = plant.value("left_joint", engine.mujoco.left_joint);
  return engine;
}

std::vector<std::string> write_track_outputs(const std::filesystem::path& dir,
                                             const std::vector<sim::SampleRecord>& samples,
                                             const nlohmann::json& record, bool with_report,
                                             const plant::EngineSettings& engine) {
  const nlohmann::json scenario = record.value("scenario", nlohmann::json::object());
  const nlohmann::json controller = record.value("controller", nlohmann::json::object());
  const std::string name = scenario.value("name", std::string("run"));
  const std::string kind = controller.value("kind", std::string("anpc"));
  const auto figures = plot::track_figures(samples, name + ", " + kind);
  const auto names = render_parallel(figures, dir / "figures");
  std::optional<report::FrameStrip> frames;
  if (engine.engine == plant::Engine::Mujoco) {
    frames = write_mujoco_frames(dir / "figures", samples, engine.mujoco);
  } else {
    remove_mujoco_frames(dir / "figures");
  }
  if (!with_report) return names;

  const int horizon = controller.value("horizon", 0);
  const double transient_s = scenario.value("transient_s", 10.0);
  report::Document doc;
  doc.title =
      "anpc track: " + name + ", " + kind + (horizon ? ", N = " + std::to_string(horizon) : "");
  doc.setup = report_setup(record);
  sim::Metrics metrics = sim::compute_metrics(samples, transient_s);
  metrics.lost =
      loss_from_json(record.value("lost", nlohmann::json()), (dir / "run.json").string());
  doc.results.push_back(result_row(name, horizon, record.value("seed", std::uint64_t{0}),
                                   transient_s, metrics, controller));
  doc.notes =
      "The paper's MSE counts every sample, so the initial offset dominates it; the RMS after "
      "the transient and the control effort say how the tracking itself went.";
  for (const auto& f : figures)
    doc.figures.push_back({f.name, f.title, dir / "figures" / (f.name + ".svg")});
  const std::string id = name + (horizon ? "-n" + std::to_string(horizon) : "");
  if (frames) doc.frame_strips.push_back(std::move(*frames));
  doc.animations.push_back(animation_of(id, doc.title, samples, scenario));
  io::write_file_atomically(dir / "report.html", report::render_html(doc));
  return names;
}

}  // namespace anpc::tool
