#include "report/mujoco_frames.hpp"

#include <mujoco/mujoco.h>
#include <png.h>

#if ANPC_HAVE_OSMESA
#include <GL/osmesa.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <type_traits>

namespace anpc::report {

std::string encode_png(std::span<const std::uint8_t> rgb, int width_px, int height_px) {
  if (width_px <= 0 || height_px <= 0 ||
      rgb.size() != 3 * static_cast<std::size_t>(width_px) * static_cast<std::size_t>(height_px)) {
    throw FrameError("encode_png: expected " + std::to_string(width_px) + " x " +
                     std::to_string(height_px) + " RGB pixels, got " + std::to_string(rgb.size()) +
                     " bytes");
  }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width_px);
  image.height = static_cast<png_uint_32>(height_px);
  image.format = PNG_FORMAT_RGB;
  const auto stride = static_cast<png_int_32>(3 * width_px);
  // Once for the size, once to write.
  png_alloc_size_t bytes = 0;
  if (png_image_write_get_memory_size(image, bytes, 0, rgb.data(), stride, nullptr) == 0) {
    throw FrameError(std::string("libpng: ") + image.message);
  }
  std::string png(bytes, '\0');
  if (png_image_write_to_memory(&image, png.data(), &bytes, 0, rgb.data(), stride, nullptr) == 0) {
    throw FrameError(std::string("libpng: ") + image.message);
  }
  png.resize(bytes);
  return png;
}

#if !ANPC_HAVE_OSMESA

bool mujoco_frames_available() { return false; }

std::vector<Frame> render_mujoco_frames(const plant::MujocoSettings&,
                                        const std::vector<sim::SampleRecord>&,
                                        const FrameSettings&) {
  throw FrameError("this build has no OSMesa to draw them with (libosmesa6-dev, then rebuild)");
}

#else

bool mujoco_frames_available() { return true; }

namespace {

// MuJoCo reports an error by calling mju_user_error, and exits the process when none is set: its
// handler must not return. While pictures are drawn, the handler jumps back into the guarded
// call that failed (call_guarded); between the two there are only MuJoCo's C frames and ones
// with nothing to destroy. The handler is MuJoCo's one global: a thread that is not drawing
// gets the handler that was there before, or, as MuJoCo's own, an exit with the message.
thread_local std::jmp_buf* t_jump = nullptr;
thread_local std::array<char, 512> t_message{};
void (*g_previous_error)(const char*) = nullptr;

void jump_back(const char* message) {
  if (t_jump == nullptr) {
    if (g_previous_error != nullptr) g_previous_error(message);
    std::fprintf(stderr, "MuJoCo error: %s\n", message);
    std::exit(EXIT_FAILURE);
  }
  std::snprintf(t_message.data(), t_message.size(), "%s", message);
  std::longjmp(*t_jump, 1);
}

// Runs call(context); false when MuJoCo reported an error in it (the message in t_message).
bool call_guarded(void (*call)(void*), void* context) {
  std::jmp_buf jump;
  t_jump = &jump;
  if (setjmp(jump) != 0) {
    t_jump = nullptr;
    return false;
  }
  call(context);
  t_jump = nullptr;
  return true;
}

// `f` must call MuJoCo only and hold nothing with a destructor (a jump skips its frame).
template <typename F>
void guarded(const char* what, F&& f) {
  using Call = std::remove_reference_t<F>;
  void (*call)(void*) = [](void* context) { (*static_cast<Call*>(context))(); };
  if (!call_guarded(call, &f)) {
    std::string message(t_message.data());
    std::replace(message.begin(), message.end(), '\n', ' ');
    throw FrameError(std::string(what) + ": " + message);
  }
}

std::mutex& drawing_mutex() {
  static std::mutex m;
  return m;
}

// mju_user_error set to jump_back while it lives (under drawing_mutex).
class ErrorHandlerScope {
 public:
  ErrorHandlerScope() : previous_(mju_user_error) {
    g_previous_error = previous_;
    mju_user_error = jump_back;
  }
  ~ErrorHandlerScope() {
    mju_user_error = previous_;
    g_previous_error = nullptr;
  }
  ErrorHandlerScope(const ErrorHandlerScope&) = delete;
  ErrorHandlerScope& operator=(const ErrorHandlerScope&) = delete;

 private:
  void (*previous_)(const char*);
};

struct GlContextDeleter {
  void operator()(std::remove_pointer_t<OSMesaContext>* c) const { OSMesaDestroyContext(c); }
};
using GlContext = std::unique_ptr<std::remove_pointer_t<OSMesaContext>, GlContextDeleter>;

// MuJoCo's abstract scene (what to draw) and its OpenGL resources (how to draw it), each freed
// by its destructor while the OpenGL context is still current.
class Scene {
 public:
  Scene(const mjModel* m, int max_geoms) {
    mjv_defaultScene(&scene);
    guarded("mjv_makeScene", [&] { mjv_makeScene(m, &scene, max_geoms); });
  }
  ~Scene() { mjv_freeScene(&scene); }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  mjvScene scene;
};

class RenderContext {
 public:
  explicit RenderContext(const mjModel* m) {
    mjr_defaultContext(&context);
    guarded("mjr_makeContext", [&] { mjr_makeContext(m, &context, mjFONTSCALE_50); });
  }
  ~RenderContext() {
    call_guarded([](void* c) { mjr_freeContext(static_cast<mjrContext*>(c)); }, &context);
  }
  RenderContext(const RenderContext&) = delete;
  RenderContext& operator=(const RenderContext&) = delete;
  mjrContext context;
};

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

bool finite_pose(const sim::SampleRecord& r) {
  return std::isfinite(r.state.x_m) && std::isfinite(r.state.y_m) &&
         std::isfinite(r.state.theta_rad);
}

// The samples nearest to `count` evenly spaced times from the first sample to the last, without
// repeats (a short run gives fewer), skipping samples whose pose is not finite.
std::vector<std::size_t> frame_samples(const std::vector<sim::SampleRecord>& samples, int count) {
  std::vector<std::size_t> usable;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    if (finite_pose(samples[k])) usable.push_back(k);
  }
  std::vector<std::size_t> picks;
  if (usable.empty() || count < 1) return picks;
  const double t0 = samples[usable.front()].t_s, t1 = samples[usable.back()].t_s;
  for (int i = 0; i < count; ++i) {
    const double t = count == 1 ? t0 : t0 + (t1 - t0) * i / (count - 1);
    const auto nearest = std::min_element(usable.begin(), usable.end(), [&](auto a, auto b) {
      return std::abs(samples[a].t_s - t) < std::abs(samples[b].t_s - t);
    });
    if (picks.empty() || picks.back() != *nearest) picks.push_back(*nearest);
  }
  return picks;
}

// A segment of a path on the floor, as a thin capsule lying on it.
void add_segment(mjvScene& scene, const std::array<double, 2>& a, const std::array<double, 2>& b,
                 double radius_m, double z_m, const std::array<float, 4>& rgba) {
  if (scene.ngeom >= scene.maxgeom) return;
  mjvGeom* g = scene.geoms + scene.ngeom++;
  mjv_initGeom(g, mjGEOM_CAPSULE, nullptr, nullptr, nullptr, rgba.data());
  mjv_makeConnector(g, mjGEOM_CAPSULE, radius_m, a[0], a[1], z_m, b[0], b[1], z_m);
  g->emission = 0.3f;
}

void add_marker(mjvScene& scene, const std::array<double, 2>& at, double radius_m,
                const std::array<float, 4>& rgba) {
  if (scene.ngeom >= scene.maxgeom) return;
  mjvGeom* g = scene.geoms + scene.ngeom++;
  const mjtNum size[3] = {radius_m, radius_m, radius_m};
  const mjtNum pos[3] = {at[0], at[1], radius_m};
  mjv_initGeom(g, mjGEOM_SPHERE, size, pos, nullptr, rgba.data());
  g->emission = 0.3f;
}

// The report animation's colours: the reference grey, the path so far blue, the reference point
// now green, the heading red; the floor's grid a little lighter than MuJoCo's floor.
constexpr std::array<float, 4> kReferenceRgba{0.3f, 0.3f, 0.3f, 1.0f};
constexpr std::array<float, 4> kTrailRgba{0.12f, 0.47f, 0.71f, 1.0f};
constexpr std::array<float, 4> kTargetRgba{0.17f, 0.63f, 0.17f, 1.0f};
constexpr std::array<float, 4> kHeadingRgba{0.75f, 0.22f, 0.17f, 1.0f};
constexpr std::array<float, 4> kGridRgba{0.78f, 0.78f, 0.74f, 1.0f};
// At most this many segments per path, so that a long run fits the scene.
constexpr std::size_t kMaxSegments = 500;
// Grid lines on the floor, fixed in the world, so that the pictures show how far the robot went.
constexpr double kGridSpacing_m = 0.25;
constexpr int kGridLinesEachSide = 4;

void add_grid(mjvScene& scene, double x_m, double y_m) {
  const double half = (kGridLinesEachSide + 0.5) * kGridSpacing_m;
  const double x0 = std::round(x_m / kGridSpacing_m) * kGridSpacing_m;
  const double y0 = std::round(y_m / kGridSpacing_m) * kGridSpacing_m;
  for (int i = -kGridLinesEachSide; i <= kGridLinesEachSide; ++i) {
    const double x = x0 + i * kGridSpacing_m, y = y0 + i * kGridSpacing_m;
    add_segment(scene, {x, y0 - half}, {x, y0 + half}, 0.0015, 0.0, kGridRgba);
    add_segment(scene, {x0 - half, y}, {x0 + half, y}, 0.0015, 0.0, kGridRgba);
  }
}

// An arrow along the heading over the robot: its body may look the same from both ends.
void add_heading(mjvScene& scene, const PlantState& pose, double height_m, double length_m) {
  if (scene.ngeom >= scene.maxgeom) return;
  mjvGeom* g = scene.geoms + scene.ngeom++;
  mjv_initGeom(g, mjGEOM_ARROW, nullptr, nullptr, nullptr, kHeadingRgba.data());
  const double c = std::cos(pose.theta_rad), s = std::sin(pose.theta_rad);
  mjv_makeConnector(g, mjGEOM_ARROW, 0.006, pose.x_m - 0.5 * length_m * c,
                    pose.y_m - 0.5 * length_m * s, height_m, pose.x_m + 0.5 * length_m * c,
                    pose.y_m + 0.5 * length_m * s, height_m);
  g->emission = 0.3f;
}

// The paths up to sample `now` (the reference whole, the robot's up to now) and the reference
// point at `now`, appended to the scene MuJoCo made of the robot.
void add_paths(mjvScene& scene, const std::vector<sim::SampleRecord>& samples, std::size_t now) {
  const std::size_t stride =
      std::max<std::size_t>(1, (samples.size() + kMaxSegments - 1) / kMaxSegments);
  const auto reference = [&](std::size_t k) {
    return std::array<double, 2>{samples[k].reference.x(), samples[k].reference.y()};
  };
  const auto actual = [&](std::size_t k) {
    return std::array<double, 2>{samples[k].state.x_m, samples[k].state.y_m};
  };
  for (std::size_t k = 0; k + 1 < samples.size(); k += stride) {
    const std::size_t next = std::min(k + stride, samples.size() - 1);
    add_segment(scene, reference(k), reference(next), 0.004, 0.001, kReferenceRgba);
  }
  for (std::size_t k = 0; k < now; k += stride) {
    const std::size_t next = std::min(k + stride, now);
    if (finite_pose(samples[k]) && finite_pose(samples[next])) {
      add_segment(scene, actual(k), actual(next), 0.005, 0.002, kTrailRgba);
    }
  }
  add_marker(scene, reference(now), 0.01, kTargetRgba);
}

}  // namespace

std::vector<Frame> render_mujoco_frames(const plant::MujocoSettings& robot_file,
                                        const std::vector<sim::SampleRecord>& samples,
                                        const FrameSettings& settings) {
  const int width = settings.width_px, height = settings.height_px;
  if (width <= 0 || height <= 0 || settings.count < 1) {
    throw FrameError("expected a positive picture size and count");
  }
  const std::vector<std::size_t> picks = frame_samples(samples, settings.count);
  if (picks.empty()) return {};
  // The disturbance, limits and events of a run change nothing a picture at rest shows.
  plant::MujocoPlant plant(robot_file, plant::Robot::Settings{});
  // The plant's model, copied to draw with: an offscreen buffer the size of the pictures, and a
  // shadow map of at most 1024 pixels a side (MuJoCo's default, 4096, takes most of the time of
  // OSMesa's software renderer and is lost on pictures this small).
  const std::unique_ptr<mjModel, ModelDeleter> model(mj_copyModel(nullptr, plant.model()));
  if (!model) throw FrameError("MuJoCo could not copy the model");
  model->vis.global.offwidth = width;
  model->vis.global.offheight = height;
  model->vis.quality.shadowsize = std::min(model->vis.quality.shadowsize, 1024);
  const mjModel* m = model.get();
  const double wheel_radius_m = plant.description().parameters.wheel_radius_m;
  const double axle_length_m = plant.description().parameters.axle_length_m;
  const std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  if (!data) throw FrameError("MuJoCo could not make its data");

  const std::lock_guard lock(drawing_mutex());
  const ErrorHandlerScope handler;
  // OSMesa's own buffer: MuJoCo draws into its offscreen buffer, which needs a current context.
  std::vector<unsigned char> window(4 * static_cast<std::size_t>(width) * height);
  const GlContext gl(OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr));
  if (!gl) throw FrameError("OSMesa could not create an OpenGL context");
  if (!OSMesaMakeCurrent(gl.get(), window.data(), GL_UNSIGNED_BYTE, width, height)) {
    throw FrameError("OSMesa could not make its context current");
  }
  Scene scene(m, m->ngeom + 2 * static_cast<int>(kMaxSegments) + 4 * kGridLinesEachSide + 16);
  RenderContext render(m);
  mjrContext& con = render.context;
  if (con.offWidth != width || con.offHeight != height) {
    throw FrameError("MuJoCo made an offscreen buffer of " + std::to_string(con.offWidth) + " x " +
                     std::to_string(con.offHeight) + ", not " + std::to_string(width) + " x " +
                     std::to_string(height));
  }
  guarded("mjr_setBuffer", [&] { mjr_setBuffer(mjFB_OFFSCREEN, &con); });
  mjvOption option;
  mjv_defaultOption(&option);
  mjvCamera camera;
  mjv_defaultCamera(&camera);
  camera.type = mjCAMERA_FREE;
  camera.azimuth = 90.0;  // looking along +y: +x to the right of the picture
  camera.elevation = settings.elevation_deg;
  camera.distance = settings.distance_m;
  const mjrRect viewport{0, 0, width, height};

  std::vector<Frame> frames;
  std::vector<unsigned char> bottom_up(3 * static_cast<std::size_t>(width) * height);
  std::vector<std::uint8_t> top_down(bottom_up.size());
  const std::size_t row = 3 * static_cast<std::size_t>(width);
  for (const std::size_t k : picks) {
    const sim::SampleRecord& r = samples[k];
    // The pose alone, so that a run's record (trajectory.csv, for `anpc plot`) gives the same
    // pictures as the run.
    PlantState pose{};
    pose.x_m = r.state.x_m;
    pose.y_m = r.state.y_m;
    pose.theta_rad = r.state.theta_rad;
    plant.reset(pose);
    mj_copyData(data.get(), m, plant.data());
    camera.lookat[0] = r.state.x_m;
    camera.lookat[1] = r.state.y_m;
    camera.lookat[2] = 0.02;
    mjvScene& s = scene.scene;
    guarded("mjv_updateScene",
            [&] { mjv_updateScene(m, data.get(), &option, nullptr, &camera, mjCAT_ALL, &s); });
    add_grid(s, r.state.x_m, r.state.y_m);
    add_paths(s, samples, k);
    add_heading(s, pose, 2.5 * wheel_radius_m, 1.2 * axle_length_m);
    guarded("mjr_render", [&] { mjr_render(viewport, &s, &con); });
    guarded("mjr_readPixels", [&] { mjr_readPixels(bottom_up.data(), nullptr, viewport, &con); });
    for (int y = 0; y < height; ++y) {
      std::copy_n(bottom_up.data() + static_cast<std::size_t>(height - 1 - y) * row, row,
                  top_down.data() + static_cast<std::size_t>(y) * row);
    }
    frames.push_back({r.t_s, encode_png(top_down, width, height), width, height});
  }
  return frames;
}

#endif

}  // namespace anpc::report
