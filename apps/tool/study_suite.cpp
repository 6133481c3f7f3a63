// A study's suite: its file read into variations and controllers, the seeds and the shards.
#include "tool/study.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "io/builtin_files.hpp"
#include "io/controller_yaml.hpp"
#include "io/error.hpp"
#include "io/number_text.hpp"
#include "io/scenario_yaml.hpp"
#include "io/yaml_reader.hpp"
#include "tool/common.hpp"

namespace anpc::tool {

namespace {

// Names go into CSV fields, file names and HTML ids.
bool is_plain_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.';
  });
}

std::string checked_name(const io::YamlReader& r) {
  const auto name = r.string("name");
  if (!name) throw r.error("name", "expected a name");
  if (!is_plain_name(*name)) {
    throw r.error("name", "expected letters, digits, '-', '_' or '.', got '" + *name + "'");
  }
  return *name;
}

// A file relative to the suite file when there is one, else the name as given (a built-in
// scenario, io::scenario_by_name_or_file).
std::string relative_to(const io::YamlReader& suite, const std::string& name_or_path) {
  if (name_or_path == "lemniscate" || name_or_path == "square") return name_or_path;
  const std::filesystem::path p(name_or_path);
  if (p.is_absolute()) return p.string();
  const std::filesystem::path beside = std::filesystem::path(suite.file()).parent_path() / p;
  std::error_code ec;
  return std::filesystem::exists(beside, ec) ? beside.string() : name_or_path;
}

// The scenario of `r`'s `scenario` key over `base`: a mapping of scenario keys, or a file.
sim::Scenario scenario_over(const io::YamlReader& r, const std::string& name,
                            const sim::Scenario& base) {
  if (!r.has("scenario")) {
    sim::Scenario s = base;
    s.name = name;
    return s;
  }
  const io::YamlReader m = r.child("scenario");
  if (!m.is_scalar() && !m.is_map()) {
    throw r.error("scenario", "expected a mapping of scenario keys or a file");
  }
  const io::YamlReader keys =
      m.is_scalar() ? io::YamlReader::load_file(
                          io::builtin_or_file(relative_to(r, m.scalar()), "scenario", "").string())
                    : m;
  // A controller section here would be read by nobody: the suite's controllers are the study's.
  if (keys.is_map() && keys.has("controller")) {
    throw keys.error("controller", "a study's controllers are its `controllers:` list");
  }
  return io::read_scenario(keys, name, base);
}

StudyController read_controller_entry(const io::YamlReader& r,
                                      const std::vector<StudyController>& builtins) {
  auto builtin = [&](const std::string& name, const io::YamlReader& at,
                     const std::string& key) -> const StudyController& {
    for (const auto& c : builtins)
      if (c.name == name) return c;
    std::string names;
    for (const auto& c : builtins) names += (names.empty() ? "" : ", ") + c.name;
    throw at.error(key, "expected one of: " + names + ", got '" + name + "'");
  };
  if (r.is_scalar()) return builtin(r.scalar(), r, "");
  r.allow_only({"name", "like", "controller"});
  StudyController c{checked_name(r), builtin(r.string("like").value_or("anpc"), r, "like").spec};
  if (r.has("controller")) io::read_controller(r.child("controller"), c.spec);
  return c;
}

template <typename T>
void require_unique(const std::vector<T>& items, const io::YamlReader& r, const std::string& key) {
  std::set<std::string> seen;
  for (const auto& item : items) {
    if (!seen.insert(item.name).second) {
      throw r.error(key, "expected different names, '" + item.name + "' is there twice");
    }
  }
}

// `text` as a whole number of type T, all of it.
template <typename T>
bool whole_number(std::string_view text, T& out) {
  const auto r = std::from_chars(text.data(), text.data() + text.size(), out);
  return !text.empty() && r.ec == std::errc() && r.ptr == text.data() + text.size();
}

}  // namespace

std::vector<StudyController> builtin_study_controllers(const ControllerSpec& base) {
  std::vector<StudyController> out;
  // adapt: the identifier's online adaptation on or off; none keeps the base's (the recipe's
  // default: on, behind its dead zone).
  auto add = [&](const std::string& name, ControllerKind kind, PredictorKind predictor,
                 std::optional<bool> adapt) {
    StudyController c{name, base};
    c.spec.kind = kind;
    c.spec.predictor = predictor;
    if (adapt) c.spec.adaptation.enabled = *adapt;
    out.push_back(std::move(c));
  };
  add("anpc", ControllerKind::Anpc, PredictorKind::Neural, std::nullopt);
  add("anpc-adaptive", ControllerKind::Anpc, PredictorKind::Neural, true);
  add("anpc-offline", ControllerKind::Anpc, PredictorKind::Neural, false);
  add("anpc-nominal", ControllerKind::Anpc, PredictorKind::Nominal, false);
  add("kanayama", ControllerKind::Kanayama, base.predictor, false);
  add("linear-mpc", ControllerKind::LinearMpc, base.predictor, false);
  return out;
}

std::vector<std::uint64_t> parse_seeds(const std::string& text, const std::string& what) {
  std::vector<std::uint64_t> seeds;
  auto fail = [&] {
    return io::InputError(what + ": expected seeds such as 1,2,7 or 1-5, got '" + text + "'");
  };
  auto number = [&](std::string_view s) {
    std::uint64_t v = 0;
    if (!whole_number(s, v)) throw fail();
    return v;
  };
  std::istringstream parts(text);
  std::string part;
  while (std::getline(parts, part, ',')) {
    const auto dash = part.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(part));
      continue;
    }
    const std::uint64_t a = number(std::string_view(part).substr(0, dash));
    const std::uint64_t b = number(std::string_view(part).substr(dash + 1));
    if (b < a || b - a > 100000) throw fail();
    for (std::uint64_t s = a; s <= b; ++s) seeds.push_back(s);
  }
  if (seeds.empty()) throw fail();
  std::set<std::uint64_t> unique(seeds.begin(), seeds.end());
  if (unique.size() != seeds.size()) {
    throw io::InputError(what + ": a seed is there twice in '" + text + "'");
  }
  return seeds;
}

Shard parse_shard(const std::string& text) {
  Shard s;
  const auto slash = text.find('/');
  if (slash == std::string::npos ||
      !whole_number(std::string_view(text).substr(0, slash), s.index) ||
      !whole_number(std::string_view(text).substr(slash + 1), s.count) || s.count < 1 ||
      s.index < 0 || s.index >= s.count) {
    throw io::InputError("--shard: expected K/N with 0 <= K < N, got '" + text + "'");
  }
  return s;
}

Suite load_suite(const std::string& name_or_path) {
  const std::string path = io::builtin_or_file(name_or_path, "--suite", "suites").string();
  const io::YamlReader r = io::YamlReader::load_file(path);
  r.allow_only({"name", "base", "scenario", "seeds", "controllers", "variations"});
  Suite suite;
  suite.name = r.string("name").value_or(std::filesystem::path(path).stem().string());

  const std::string base_name = relative_to(r, r.string("base").value_or("lemniscate"));
  const sim::Scenario base = scenario_over(r, "base", io::scenario_by_name_or_file(base_name));
  const ControllerSpec base_spec = controller_spec_from(base_name);

  if (!r.has("seeds")) throw r.error("seeds", "expected the seeds, e.g. [1, 2, 3] or 1-5");
  const io::YamlReader seeds = r.child("seeds");
  if (seeds.is_sequence()) {
    std::string list;
    for (std::size_t i = 0; i < seeds.size(); ++i)
      list += (i ? "," : "") + seeds.element(i).scalar();
    suite.seeds = parse_seeds(list, path + ": seeds");
  } else {
    suite.seeds = parse_seeds(seeds.scalar(), path + ": seeds");
  }

  const std::vector<StudyController> builtins = builtin_study_controllers(base_spec);
  if (r.has("controllers")) {
    const io::YamlReader list = r.child("controllers");
    if (!list.is_sequence() || list.size() == 0) {
      throw r.error("controllers", "expected a list of controllers");
    }
    for (std::size_t i = 0; i < list.size(); ++i) {
      suite.controllers.push_back(read_controller_entry(list.element(i), builtins));
    }
    require_unique(suite.controllers, r, "controllers");
  } else {
    suite.controllers = builtins;
  }

  if (!r.has("variations")) throw r.error("variations", "expected a list of variations");
  const io::YamlReader list = r.child("variations");
  if (!list.is_sequence() || list.size() == 0) {
    throw r.error("variations", "expected a list of variations");
  }
  for (std::size_t i = 0; i < list.size(); ++i) {
    const io::YamlReader v = list.element(i);
    v.allow_only({"name", "base", "scenario"});
    const std::string name = checked_name(v);
    sim::Scenario own_base = base;
    if (const auto b = v.string("base")) {
      own_base = scenario_over(r, name, io::scenario_by_name_or_file(relative_to(v, *b)));
    }
    sim::Scenario s = scenario_over(v, name, own_base);
    s.name = name;
    // A study ranks the RMS after the transient, which a shorter run does not have.
    const double run_s = sim::duration(s, *load_trajectory(s));
    if (run_s < s.transient_s - 1e-9) {
      throw v.error("scenario", "expected runs at least as long as the transient of " +
                                    io::number_text(s.transient_s) +
                                    " s, after which the study ranks them, got runs of " +
                                    io::number_text(run_s) + " s (set duration_s or transient_s)");
    }
    suite.variations.push_back({name, std::move(s)});
  }
  require_unique(suite.variations, r, "variations");
  return suite;
}

nlohmann::json suite_json(const Suite& suite) {
  nlohmann::json j;
  j["name"] = suite.name;
  j["seeds"] = suite.seeds;
  for (const auto& v : suite.variations) {
    j["variations"].push_back({{"name", v.name}, {"scenario", io::to_json(v.scenario)}});
  }
  for (const auto& c : suite.controllers) {
    j["controllers"].push_back({{"name", c.name}, {"controller", io::controller_to_json(c.spec)}});
  }
  return nlohmann::json::parse(j.dump());
}

Suite suite_names(const nlohmann::json& j, const std::string& file) {
  Suite suite;
  try {
    suite.name = j.at("name").get<std::string>();
    suite.seeds = j.at("seeds").get<std::vector<std::uint64_t>>();
    for (const auto& v : j.at("variations")) {
      suite.variations.push_back({v.at("name").get<std::string>(), {}});
    }
    for (const auto& c : j.at("controllers")) {
      suite.controllers.push_back({c.at("name").get<std::string>(), {}});
    }
  } catch (const nlohmann::json::exception& e) {
    throw io::InputError(file + ": key 'suite': not a study's suite (" + e.what() + ")");
  }
  return suite;
}

}  // namespace anpc::tool
