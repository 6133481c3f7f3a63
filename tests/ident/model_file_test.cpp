// The identifier's model file: a bit-exact round trip, and every way a file can be wrong.
#include <gtest/gtest.h>

#include <fstream>

#include "anpc_test/cli_runner.hpp"
#include "io/error.hpp"
#include "io/model_json.hpp"
#include "test_models.hpp"

namespace {
using namespace anpc;
using nlohmann::json;

ident::IdentifierModel sample_model() {
  auto m =
      anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc, 12, 5);
  m.network.mutable_parameters()[0] = 1.0 / 3.0;  // a number with no short decimal form
  m.training.optimizer = "levenberg_marquardt";
  m.training.seed = 18446744073709551615ULL;
  m.training.training_samples = 1000;
  m.training.validation_loss = 1.2345678901234567e-7;
  return m;
}

TEST(ModelFile, RoundTripIsBitExact) {
  anpc_test::TempDir dir;
  const auto m = sample_model();
  io::save_model(dir / "model.json", m);
  const auto back = io::load_model((dir / "model.json").string());
  EXPECT_EQ(back.form, m.form);
  EXPECT_EQ(back.coordinates, m.coordinates);
  EXPECT_EQ(back.sample_time_s, m.sample_time_s);
  EXPECT_EQ(back.torque_history, m.torque_history);
  EXPECT_EQ(back.network.topology(), m.network.topology());
  EXPECT_EQ(back.network.parameters(), m.network.parameters());
  EXPECT_EQ(back.network.alpha(), m.network.alpha());
  EXPECT_EQ(back.network.beta(), m.network.beta());
  EXPECT_EQ(back.scaling.input_offset, m.scaling.input_offset);
  EXPECT_EQ(back.scaling.input_scale, m.scaling.input_scale);
  EXPECT_EQ(back.scaling.output_offset, m.scaling.output_offset);
  EXPECT_EQ(back.scaling.output_scale, m.scaling.output_scale);
  EXPECT_EQ(back.training.seed, m.training.seed);
  EXPECT_EQ(back.training.validation_loss, m.training.validation_loss);
  EXPECT_EQ(io::model_to_json(back), io::model_to_json(m));
}

// Loading `j` fails with a message naming the file and `field`.
void expect_rejected(const json& j, const std::string& field, const std::string& what = "") {
  try {
    (void)io::model_from_json(j, "m.json");
    ADD_FAILURE() << "accepted a model with a bad " << field;
  } catch (const io::InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("m.json"), std::string::npos) << message;
    EXPECT_NE(message.find(field), std::string::npos) << message;
    if (!what.empty()) {
      EXPECT_NE(message.find(what), std::string::npos) << message;
    }
  }
}

TEST(ModelFile, EveryMissingFieldIsNamed) {
  const json good = io::model_to_json(sample_model());
  for (const auto& [key, value] : good.items()) {
    if (key == "weights_layout") continue;  // a comment for readers
    if (key == "torque_history") continue;  // optional (OptionalTorqueHistory)
    json j = good;
    j.erase(key);
    expect_rejected(j, key, "missing");
    if (value.is_object()) {
      for (const auto& [inner, unused] : value.items()) {
        json k = good;
        k[key].erase(inner);
        expect_rejected(k, key + "." + inner, "missing");
      }
    }
  }
}

// A file without torque_history is a model with one torque back; a history the inputs do not
// fit, or one out of range, is named.
TEST(ModelFile, OptionalTorqueHistory) {
  json j = io::model_to_json(sample_model());
  j.erase("torque_history");
  EXPECT_EQ(io::model_from_json(j, "m.json").torque_history, 1);
  auto two = anpc_test::random_model(ident::ModelForm::Increment, ident::IncrementCoordinates::Arc,
                                     12, 5, 2);
  const json good = io::model_to_json(two);
  EXPECT_EQ(io::model_from_json(good, "m.json").torque_history, 2);
  EXPECT_EQ(io::model_to_json(io::model_from_json(good, "m.json")), good);
  j = good;
  j["torque_history"] = 1;
  expect_rejected(j, "sizes.inputs", "torque_history 1");
  for (const int bad : {0, ident::kMaxTorqueHistory + 1}) {
    j = good;
    j["torque_history"] = bad;
    expect_rejected(j, "torque_history", "expected an integer in [1, ");
  }
}

TEST(ModelFile, WrongSizesAreNamed) {
  const json good = io::model_to_json(sample_model());
  json j = good;
  j["weights"].erase(j["weights"].size() - 1);
  expect_rejected(j, "weights", "expected");
  j = good;
  j["alpha"].push_back(0.5);
  expect_rejected(j, "alpha");
  j = good;
  j["scaling"]["input_scale"].erase(0);
  expect_rejected(j, "scaling.input_scale");
  j = good;
  j["sizes"]["hidden"] = 6;
  expect_rejected(j, "sizes.parameters");
  j = good;
  j["sizes"]["inputs"] = 5;
  expect_rejected(j, "sizes.inputs");
  j = good;
  j["sizes"]["outputs"] = 2;
  expect_rejected(j, "sizes.outputs");
}

TEST(ModelFile, NonFiniteAndOutOfRangeNumbersAreNamed) {
  const json good = io::model_to_json(sample_model());
  json j = good;
  j["weights"][3] = nullptr;  // what a NaN becomes in JSON
  expect_rejected(j, "weights", "finite");
  j = good;
  j["sample_time_s"] = -0.5;
  expect_rejected(j, "sample_time_s", "> 0");
  j = good;
  j["weights"][0] = "1.0";
  expect_rejected(j, "weights");
  j = good;
  j["alpha"][0] = 1.0;
  expect_rejected(j, "alpha", "(0, 1)");
  j = good;
  j["scaling"]["output_scale"][1] = 0.0;
  expect_rejected(j, "scaling.output_scale", "> 0");
  j = good;
  j["training"]["parallel_loss"] = nullptr;
  expect_rejected(j, "training.parallel_loss");
}

TEST(ModelFile, WrongVersionFormAndKindAreNamed) {
  const json good = io::model_to_json(sample_model());
  json j = good;
  j["format_version"] = io::kModelFormatVersion + 1;
  expect_rejected(j, "format_version", "expected 1");
  j = good;
  j["format"] = "something-else";
  expect_rejected(j, "format");
  j = good;
  j["form"] = "absolute";
  expect_rejected(j, "form", "absolute");
  j = good;
  j["coordinates"] = 3;
  expect_rejected(j, "coordinates", "string");
  expect_rejected(json::array({1, 2}), "m.json");
}

TEST(ModelFile, UnreadableAndNonJsonFilesAreNamed) {
  anpc_test::TempDir dir;
  // A number too large for a double (JSON has no infinity) is refused while parsing.
  std::string text = io::model_to_json(sample_model()).dump();
  text.replace(text.find("\"sample_time_s\":0.5"), 19, "\"sample_time_s\":1e999");
  dir.write("huge.json", text);
  try {
    (void)io::load_model((dir / "huge.json").string());
    ADD_FAILURE();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("huge.json"), std::string::npos);
  }
  EXPECT_THROW((void)io::load_model((dir / "absent.json").string()), io::InputError);
  dir.write("bad.json", "{ not json");
  try {
    (void)io::load_model((dir / "bad.json").string());
    ADD_FAILURE();
  } catch (const io::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos);
  }
}

}  // namespace
