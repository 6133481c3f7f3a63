// Bad input files, end to end: a model file with a number JSON cannot hold (NaN, an infinity, a
// number beyond a double) and a reference trajectory with too few rows each exit with code 2, one
// line on stderr naming the file and the field (or what is missing), and no output folder.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "anpc_test/cli_runner.hpp"

namespace {
using anpc_test::read_text;
using anpc_test::run_cli;
using anpc_test::TempDir;

constexpr const char* kFastController = " --predictor nominal --feedforward model-inverse";

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

// A valid model file of the seed corpus with `from` replaced by `to` (once).
std::string edited_seed(const std::string& seed, const std::string& from, const std::string& to) {
  std::string text = read_text(std::filesystem::path(ANPC_SOURCE_DIR) / "fuzz" / "corpus" / seed);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// `anpc ARGS --out DIR/out` refuses: exit 2, one line naming `file` and containing `expected`,
// nothing written.
void expect_refused(const TempDir& dir, const std::string& args, const std::filesystem::path& file,
                    const std::string& expected) {
  const auto out = dir / "out";
  const auto r = run_cli(args + " --no-plots --out " + quoted(out), dir);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_FALSE(r.signaled);
  ASSERT_EQ(lines_of(r.err).size(), 1u) << r.err;
  EXPECT_EQ(r.err.rfind("anpc: " + file.string() + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out)) << args;
}

TEST(BadInput, ANonFiniteNumberInTheIdentifierModelNamesTheField) {
  TempDir dir;
  const auto file = dir / "model.json";
  const struct {
    const char* from;
    const char* to;
    const char* expected;
  } cases[] = {
      {"\"sample_time_s\": 0.5", "\"sample_time_s\": NaN",
       "key 'sample_time_s': expected a finite number, got 'NaN' (line "},
      {"\"alpha\": [\n  0.3", "\"alpha\": [\n  Infinity",
       "key 'alpha[0]': expected a finite number, got 'Infinity' (line "},
      {"\"input_scale\": [\n   1.0,\n   1.0", "\"input_scale\": [\n   1.0,\n   -Infinity",
       "key 'scaling.input_scale[1]': expected a finite number, got '-Infinity' (line "},
      {"\"validation_loss\": 0.03", "\"validation_loss\": 1e999",
       "key 'training.validation_loss': expected a finite number, got '1e999' (line "},
  };
  for (const auto& c : cases) {
    dir.write("model.json", edited_seed("identifier_model/paper-2-hidden.json", c.from, c.to));
    expect_refused(dir, std::string("track") + kFastController + " --model " + quoted(file), file,
                   c.expected);
  }
}

TEST(BadInput, ANonFiniteNumberInTheFeedforwardModelNamesTheField) {
  TempDir dir;
  const auto file = dir / "feedforward.json";
  dir.write("feedforward.json", edited_seed("feedforward_model/increment-2-hidden.json",
                                            "\"weights\": [\n  ", "\"weights\": [\n  nan, "));
  expect_refused(dir,
                 std::string("track") + kFastController + " --feedforward-model " + quoted(file),
                 file, "key 'weights[0]': expected a finite number, got 'nan' (line 15, column 3)");
}

TEST(BadInput, JsonThatIsNotJsonSaysWhereAndWhy) {
  TempDir dir;
  const auto file = dir / "model.json";
  dir.write("model.json", "{\"format\": \"anpc-identifier\",\n \"sizes\": {\"inputs\": 5,}}");
  expect_refused(dir, std::string("track") + kFastController + " --model " + quoted(file), file,
                 "key 'sizes.inputs': not valid JSON: syntax error while parsing object key - "
                 "unexpected '}'; expected string literal (line 2, column 24)");
}

TEST(BadInput, AReferenceWithFewerThanTwoRowsSaysHowManyItHas) {
  TempDir dir;
  dir.write("lap.yaml", "trajectory: {kind: file, file: reference.csv}\n");
  const auto file = dir / "reference.csv";
  const std::string header = "t,x,y\n";
  const std::string rows[] = {"", "0,0,0\n"};
  for (int n = 0; n < 2; ++n) {
    dir.write("reference.csv", header + rows[n]);
    expect_refused(dir, "track --scenario " + quoted(dir / "lap.yaml") + kFastController, file,
                   "expected at least two data rows of t,x,y[,theta] after the header, got " +
                       std::to_string(n));
  }
}

}  // namespace

namespace {
// A key given twice in a scenario, its controller section or a study's suite is refused, naming
// the key and both lines: yaml-cpp would keep the first and drop the second silently.
TEST(BadInput, AKeyGivenTwiceNamesTheKeyAndBothLines) {
  TempDir dir;
  const auto scenario = dir / "twice.yaml";
  dir.write("twice.yaml", "name: twice\nseed: 1\ntrajectory: lemniscate\nseed: 2\n");
  expect_refused(dir, "track --scenario " + quoted(scenario), scenario,
                 "key 'seed': given twice (lines 2 and 4)");
  dir.write("twice.yaml", "controller:\n  q: 1\n  r: 0.1\n  q: 10\n");
  expect_refused(dir, "track --scenario " + quoted(scenario), scenario,
                 "key 'controller.q': given twice (lines 2 and 4)");
  const auto suite = dir / "suite.yaml";
  dir.write("suite.yaml", "seeds: [1]\nseeds: [2]\nvariations: [{name: a}]\n");
  expect_refused(dir, "study --suite " + quoted(suite), suite,
                 "key 'seeds': given twice (lines 1 and 2)");
}
}  // namespace

namespace {
// A study ranks the RMS after the transient: a variation whose runs end before it has nothing to
// rank and is refused before any run.
TEST(BadInput, AStudyVariationShorterThanItsTransientIsRefused) {
  TempDir dir;
  const auto suite = dir / "suite.yaml";
  dir.write("suite.yaml",
            "seeds: [1]\ncontrollers: [kanayama]\nvariations:\n  - name: short\n"
            "    scenario: {duration_s: 4}\n");
  expect_refused(dir, "study --suite " + quoted(suite), suite,
                 "key 'variations[0].scenario': expected runs at least as long as the transient "
                 "of 10 s, after which the study ranks them, got runs of 4 s (set duration_s or "
                 "transient_s)");
}
}  // namespace

namespace {
// yaml-cpp refuses nesting beyond its recursion limit with the message "bad file".
TEST(BadInput, YamlNestedTooDeepSaysSo) {
  TempDir dir;
  const auto scenario = dir / "deep.yaml";
  dir.write("deep.yaml", "seed: " + std::string(100000, '[') + std::string(100000, ']') + "\n");
  expect_refused(dir, "track --scenario " + quoted(scenario), scenario,
                 "not valid YAML at line 1: nested too deep for the reader (yaml-cpp stops at a "
                 "depth of");
}
}  // namespace
