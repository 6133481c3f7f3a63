// The report's pictures of a MuJoCo robot (apps/report/mujoco_frames.hpp): a MuJoCo run's
// report.html shows a strip of them after the path figure and writes them as PNG files, each a
// picture of the right size with something in it; a catalogue run's report has none; without a
// usable OpenGL the run still succeeds, with one warning and no pictures. And the renderer on
// its own: a picture per evenly spaced time, a different picture for a different pose.
#include <gtest/gtest.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "anpc_test/cli_runner.hpp"
#include "report/mujoco_frames.hpp"

namespace {

namespace fs = std::filesystem;
using anpc_test::CliResult;
using anpc_test::read_text;
using anpc_test::run_cli;
using anpc_test::TempDir;

constexpr int kWidth = 320, kHeight = 240;
constexpr const char* kWarning = "warning: no MuJoCo frames:";
const std::string kMujocoRun =
    "track --scenario configs/mujoco/lemniscate.yaml --controller kanayama --duration 5";

struct Picture {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;
  /// How many different colours it has (a uniform picture has one).
  [[nodiscard]] std::size_t colours() const {
    std::vector<unsigned> c;
    for (std::size_t i = 0; i + 2 < rgb.size(); i += 3) {
      c.push_back((unsigned{rgb[i]} << 16) | (unsigned{rgb[i + 1]} << 8) | rgb[i + 2]);
    }
    std::sort(c.begin(), c.end());
    return static_cast<std::size_t>(std::unique(c.begin(), c.end()) - c.begin());
  }
};

// libpng's reading of PNG bytes; nullopt when they are not a PNG file.
std::optional<Picture> decode_png(const std::string& bytes) {
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_memory(&image, bytes.data(), bytes.size()) == 0) {
    return std::nullopt;
  }
  image.format = PNG_FORMAT_RGB;
  Picture p;
  p.width = static_cast<int>(image.width);
  p.height = static_cast<int>(image.height);
  p.rgb.resize(PNG_IMAGE_SIZE(image));
  if (png_image_finish_read(&image, nullptr, p.rgb.data(), 0, nullptr) == 0) return std::nullopt;
  return p;
}

std::string decode_base64(const std::string& text) {
  static const std::string alphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned bits = 0;
  int count = 0;
  for (char c : text) {
    if (c == '=') break;
    const std::size_t v = alphabet.find(c);
    if (v == std::string::npos) return "";
    bits = (bits << 6) | static_cast<unsigned>(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out += static_cast<char>((bits >> count) & 0xFFU);
    }
  }
  return out;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

std::vector<fs::path> frame_files(const fs::path& figures) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(figures, ec)) {
    if (e.path().filename().string().starts_with("mujoco_frame_")) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// The PNG bytes of picture `k` of the strip: its img's data: URI.
std::string embedded_png(const std::string& page, int k) {
  char id[48];
  std::snprintf(id, sizeof id, "id=\"frame-mujoco-%02d\"", k);
  const std::size_t at = page.find(id);
  if (at == std::string::npos) return "";
  const std::string prefix = "src=\"data:image/png;base64,";
  const std::size_t begin = page.find(prefix, at);
  if (begin == std::string::npos) return "";
  const std::size_t data = begin + prefix.size();
  return decode_base64(page.substr(data, page.find('"', data) - data));
}

class MujocoFrames : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scratch_ = std::make_unique<TempDir>();
    mujoco_ = run_cli(kMujocoRun + " --out '" + (*scratch_ / "mujoco").string() + "'", *scratch_);
    catalogue_ = run_cli("track --controller kanayama --duration 5 --out '" +
                             (*scratch_ / "catalogue").string() + "'",
                         *scratch_);
    // Mesa then offers OpenGL 1.1, below the 1.5 that mjr_makeContext needs: MuJoCo's error.
    setenv("MESA_GL_VERSION_OVERRIDE", "1.1", 1);
    old_gl_ = run_cli(kMujocoRun + " --out '" + (*scratch_ / "old-gl").string() + "'", *scratch_);
    unsetenv("MESA_GL_VERSION_OVERRIDE");
  }
  static void TearDownTestSuite() { scratch_.reset(); }
  void SetUp() override {
    if (!anpc::report::mujoco_frames_available()) {
      GTEST_SKIP() << "built without OSMesa: no pictures to test";
    }
  }
  static fs::path dir(const std::string& name) { return *scratch_ / name; }

  static inline std::unique_ptr<TempDir> scratch_;
  static inline CliResult mujoco_, catalogue_, old_gl_;
};

TEST_F(MujocoFrames, AMujocoRunsReportShowsEightPicturesAfterThePathFigure) {
  ASSERT_EQ(mujoco_.exit_code, 0) << mujoco_.err;
  EXPECT_EQ(mujoco_.err.find(kWarning), std::string::npos) << mujoco_.err;
  const std::string page = read_text(dir("mujoco") / "report.html");
  const std::size_t path = page.find("<figure id=\"fig-path\"");
  const std::size_t strip = page.find("<figure id=\"frames-mujoco\"");
  const std::size_t next = page.find("<figure id=\"fig-orientation\"");
  ASSERT_NE(path, std::string::npos);
  ASSERT_NE(strip, std::string::npos) << "no strip of pictures in the report";
  ASSERT_NE(next, std::string::npos);
  EXPECT_LT(path, strip);
  EXPECT_LT(strip, next);
  EXPECT_EQ(count_of(page, "<figure id=\"frame-mujoco-"), 8U);
  // Captions at evenly spaced times of the 5 s run (samples every 0.5 s).
  EXPECT_NE(page.find("<figcaption>t = 0.0 s</figcaption>"), std::string::npos);
  EXPECT_NE(page.find("<figcaption>t = 5.0 s</figcaption>"), std::string::npos);
}

TEST_F(MujocoFrames, EachPictureIsAPngOfTheRightSizeWithSomethingInIt) {
  ASSERT_EQ(mujoco_.exit_code, 0) << mujoco_.err;
  const std::string page = read_text(dir("mujoco") / "report.html");
  const auto files = frame_files(dir("mujoco") / "figures");
  ASSERT_EQ(files.size(), 8U);
  for (int k = 0; k < 8; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "mujoco_frame_%02d.png", k);
    EXPECT_EQ(files[static_cast<std::size_t>(k)].filename(), name);
    const std::string png = read_text(files[static_cast<std::size_t>(k)]);
    EXPECT_EQ(embedded_png(page, k), png) << "the report embeds the file " << name;
    const auto picture = decode_png(png);
    ASSERT_TRUE(picture) << name << " is not a PNG file";
    EXPECT_EQ(picture->width, kWidth) << name;
    EXPECT_EQ(picture->height, kHeight) << name;
    // The floor, its grid, the robot, the paths: many colours, shaded.
    EXPECT_GT(picture->colours(), 50U) << name;
  }
}

TEST_F(MujocoFrames, ACatalogueRunsReportHasNoPictures) {
  ASSERT_EQ(catalogue_.exit_code, 0) << catalogue_.err;
  EXPECT_EQ(catalogue_.err.find(kWarning), std::string::npos) << catalogue_.err;
  const std::string page = read_text(dir("catalogue") / "report.html");
  ASSERT_NE(page.find("<figure id=\"fig-path\""), std::string::npos);
  EXPECT_EQ(page.find("frames-"), std::string::npos);
  EXPECT_EQ(page.find("data:image/png"), std::string::npos);
  EXPECT_EQ(page.find(".strip"), std::string::npos) << "the strip's style in a page without one";
  EXPECT_TRUE(frame_files(dir("catalogue") / "figures").empty());
}

TEST_F(MujocoFrames, WithoutAUsableOpenGlTheRunSucceedsWithOneWarningAndNoPictures) {
  ASSERT_EQ(old_gl_.exit_code, 0) << old_gl_.err;
  EXPECT_FALSE(old_gl_.signaled);
  EXPECT_EQ(count_of(old_gl_.err, kWarning), 1U) << old_gl_.err;
  EXPECT_NE(old_gl_.err.find("OpenGL"), std::string::npos) << old_gl_.err;
  const std::string page = read_text(dir("old-gl") / "report.html");
  ASSERT_NE(page.find("<figure id=\"fig-path\""), std::string::npos) << "the report is whole";
  ASSERT_NE(page.find("</html>"), std::string::npos);
  EXPECT_EQ(page.find("frames-mujoco"), std::string::npos);
  EXPECT_TRUE(frame_files(dir("old-gl") / "figures").empty());
}

// The renderer on its own, on samples made by hand.
anpc::plant::MujocoSettings paper_robot() {
  anpc::plant::MujocoSettings s;
  s.model_file = std::string(ANPC_SOURCE_DIR) + "/configs/robots/paper.xml";
  s.model_xml = read_text(s.model_file);
  return s;
}

std::vector<anpc::sim::SampleRecord> straight_run(int samples, double heading_rad) {
  std::vector<anpc::sim::SampleRecord> run(static_cast<std::size_t>(samples));
  for (int k = 0; k < samples; ++k) {
    auto& r = run[static_cast<std::size_t>(k)];
    r.t_s = 0.5 * k;
    r.state.x_m = 0.05 * k * std::cos(heading_rad);
    r.state.y_m = 0.05 * k * std::sin(heading_rad);
    r.state.theta_rad = heading_rad;
    r.reference = anpc::Pose(r.state.x_m, r.state.y_m + 0.1, heading_rad);
  }
  return run;
}

TEST_F(MujocoFrames, PicturesAtEvenlySpacedTimesAndFewerForAShortRun) {
  anpc::report::FrameSettings settings;
  settings.count = 5;
  const auto frames =
      anpc::report::render_mujoco_frames(paper_robot(), straight_run(21, 0.0), settings);
  ASSERT_EQ(frames.size(), 5U);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_DOUBLE_EQ(frames[k].t_s, 2.5 * static_cast<double>(k));
    EXPECT_EQ(frames[k].width_px, kWidth);
    EXPECT_EQ(frames[k].height_px, kHeight);
  }
  EXPECT_EQ(anpc::report::render_mujoco_frames(paper_robot(), straight_run(3, 0.0)).size(), 3U);
  EXPECT_TRUE(anpc::report::render_mujoco_frames(paper_robot(), {}).empty());
}

TEST_F(MujocoFrames, ARobotTurnedAQuarterLooksDifferent) {
  anpc::report::FrameSettings settings;
  settings.count = 1;
  const auto east =
      anpc::report::render_mujoco_frames(paper_robot(), straight_run(1, 0.0), settings);
  const auto north = anpc::report::render_mujoco_frames(
      paper_robot(), straight_run(1, std::numbers::pi / 2), settings);
  ASSERT_EQ(east.size(), 1U);
  ASSERT_EQ(north.size(), 1U);
  const auto a = decode_png(east[0].png), b = decode_png(north[0].png);
  ASSERT_TRUE(a && b);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a->rgb.size(); ++i) differ += a->rgb[i] != b->rgb[i] ? 1 : 0;
  // The robot covers a few thousand of the 76800 pixels.
  EXPECT_GT(differ, 1000U);
}

}  // namespace
