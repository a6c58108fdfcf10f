// Rendering on Mesa's llvmpipe (EGL surfaceless, OpenGL 3.3 core, no GPU):
//  - the reference: a bare EGL program written here (its own display,
//    context, framebuffer, a Lambert shader) drawing the same triangles as
//    servosim's standard square scene (the plate as a box, 12 triangles; its
//    dots, 8 discs of 128 triangles each: 4 on each face of the plate, as
//    host::draw_list paints a point inside a box; 1036 triangles; lit by
//    CameraImages' headlight), built once
//    on the CPU and uploaded once, then per frame: draw, glReadPixels of the
//    colour (and a variant with colour, float depth and ids in one pass);
//  - the same bare program drawing a 10 000-triangle sheet (the issue's
//    "llvmpipe renders a 10k-triangle scene at about 115 fps");
//  - servosim's renderer on the same scene (render::Renderer::render: CPU
//    triangulation, 4x MSAA colour pass and resolve, a second pass for ids
//    and depth, three read-backs, depth to metres), alone and with the
//    camera_points plugin's work on the image (vision::find_dots on the
//    colour, match_dots to the predicted points);
//  - a whole rendered 4-point run (square_ibvs_mean.yaml, mode: rendered)
//    through host::Simulation: simulated seconds per wall second;
//  - the stages of servosim's frame, each timed alone (glFinish between
//    them), and of the feature extraction.
// llvmpipe rasterizes in its own threads: every benchmark is timed by the
// wall clock (UseRealTime), its CPU column the whole process's CPU time.
// Each benchmark draws one untimed frame first (llvmpipe compiles shader
// variants at the first draw, ~0.3 s). At the end: servosim / bare EGL
// ratios of the time per frame (bench_ratios.hpp).
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "bench_ratios.hpp"
#include "servosim/host/camera_images.hpp"
#include "servosim/host/model.hpp"
#include "servosim/host/scene_view.hpp"
#include "servosim/host/simulation.hpp"
#include "servosim/render/draw_list.hpp"
#include "servosim/render/image.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/scene/scene_loader.hpp"
#include "servosim/world/world.hpp"
#include "scene_params.hpp"
#include "vision.hpp"

namespace {

using namespace servosim;
using Clock = std::chrono::steady_clock;

const std::string kScene = std::string(SERVOSIM_SOURCE_DIR) + "/scenes/square_ibvs_mean.yaml";

// ------------------------------------------------------------ the scene --

// The standard square scene at its initial pose, as a run's first render sees it.
struct SquareScene {
  std::shared_ptr<const host::Model> model;
  std::unique_ptr<world::World> world;
  render::DrawList draw_list;
  render::PinholeCamera camera;
  std::vector<Eigen::Vector2d> predicted;  // the 4 points' exact projections, pixels

  SquareScene() {
    model = host::make_model(scene::load_scene(kScene));
    world = std::make_unique<world::World>(model->world());
    const scene::Scene& s = model->scene();
    const Pose wMc = world->wMf(world->frame_index(s.cameras.front().name));
    draw_list = host::draw_list(*world, s);
    draw_list.light.direction = wMc.linear().col(2);  // CameraImages' headlight: what faces the camera is lit
    camera = host::pinhole(s.cameras.front(), wMc);
    const Pose cMo = wMc.inverse() * world->wMf(world->frame_index(s.targets.front().body));
    for (const Vector3& p : s.targets.front().points) {
      const Vector3 c = cMo * p;
      predicted.emplace_back(camera.cx + camera.fx * c.x() / c.z(), camera.cy + camera.fy * c.y() / c.z());
    }
  }
};

const SquareScene& square_scene() {
  static const SquareScene s;
  return s;
}

// --------------------------------------------------- the bare EGL program --

struct BareVertex {
  float position[3];  // camera frame
  float normal[3];
  float colour[3];
  std::uint32_t id;
};

// Triangles drawn in one call: the surfaces, or one decal (polygon offset).
struct Batch {
  GLint first = 0;
  GLsizei count = 0;
  bool decal = false;
};

struct Geometry {
  std::vector<BareVertex> vertices;
  std::vector<Batch> batches;
  std::size_t triangles() const { return vertices.size() / 3; }
};

// The DrawList's shapes as triangles in the camera frame, with
// engine/render/src/triangles.cpp's tessellation (a box: 2 triangles a face;
// a disc: a fan of 128). Surfaces first, then each decal in list order.
Geometry triangulate(const render::DrawList& list, const Pose& wMc) {
  Geometry g;
  const Pose cMw = wMc.inverse();
  auto emit = [&](const render::Object& o, const Pose& cMo, const Vector3& a, const Vector3& b, const Vector3& c,
                  const Vector3& n) {
    for (const Vector3* p : {&a, &b, &c}) {
      const Vector3 q = cMo * *p, m = cMo.linear() * n;
      BareVertex v{};
      for (int k = 0; k < 3; ++k) {
        v.position[k] = static_cast<float>(q[k]);
        v.normal[k] = static_cast<float>(m[k]);
        v.colour[k] = static_cast<float>(o.colour[k]);
      }
      v.id = o.id;
      g.vertices.push_back(v);
    }
  };
  for (const int pass : {0, 1}) {  // 0: surfaces, 1: decals
    for (const render::Object& o : list.objects) {
      const Pose cMo = cMw * o.wMo;
      const std::size_t begin = g.vertices.size();
      if (const auto* box = std::get_if<render::Box>(&o.geometry)) {
        if (pass != 0) continue;
        const Vector3 h = 0.5 * box->size;
        for (int a = 0; a < 3; ++a) {
          const int b = (a + 1) % 3, c = (a + 2) % 3;
          for (const double s : {-1.0, 1.0}) {
            Vector3 n = Vector3::Zero(), eb = Vector3::Zero(), ec = Vector3::Zero();
            n[a] = s;
            eb[b] = h[b];
            ec[c] = h[c];
            const Vector3 m = s * h[a] * Vector3::Unit(a);
            emit(o, cMo, m - eb - ec, m + eb - ec, m + eb + ec, n);
            emit(o, cMo, m - eb - ec, m + eb + ec, m - eb + ec, n);
          }
        }
      } else if (const auto* disc = std::get_if<render::Disc>(&o.geometry)) {
        if (pass != 1) continue;
        const Vector3 n = disc->normal.normalized();
        const Vector3 e1 = (std::abs(n.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY()).cross(n).normalized();
        const Vector3 e2 = n.cross(e1);
        constexpr int kSides = 128;
        for (int j = 0; j < kSides; ++j) {
          const double p0 = 2.0 * M_PI * j / kSides, p1 = 2.0 * M_PI * (j + 1) / kSides;
          emit(o, cMo, disc->centre, disc->centre + disc->radius * (std::cos(p0) * e1 + std::sin(p0) * e2),
               disc->centre + disc->radius * (std::cos(p1) * e1 + std::sin(p1) * e2), n);
        }
      } else {
        throw std::runtime_error("render_bench: the square scene has a shape the bare program does not draw");
      }
      const auto count = static_cast<GLsizei>(g.vertices.size() - begin);
      if (pass == 0 && !g.batches.empty() && !g.batches.back().decal)
        g.batches.back().count += count;
      else
        g.batches.push_back({static_cast<GLint>(begin), count, pass == 1});
    }
  }
  return g;
}

// A 0.3 m x 0.3 m sheet with a bump, 50 x 100 quads (10 000 triangles), 0.75 m
// in front of the camera: it covers about 320 x 320 pixels, as the plate.
Geometry sheet_10k() {
  Geometry g;
  const int nx = 50, ny = 100;
  auto at = [&](int i, int j) {
    const double x = -0.15 + 0.3 * i / nx, y = -0.15 + 0.3 * j / ny;
    return Vector3(x, y, 0.75 + 0.02 * std::cos(10.0 * x) * std::cos(10.0 * y));
  };
  auto emit = [&](const Vector3& a, const Vector3& b, const Vector3& c) {
    const Vector3 n = (b - a).cross(c - a).normalized();
    for (const Vector3* p : {&a, &b, &c}) {
      BareVertex v{};
      for (int k = 0; k < 3; ++k) {
        v.position[k] = static_cast<float>((*p)[k]);
        v.normal[k] = static_cast<float>(n[k]);
        v.colour[k] = 0.8f;
      }
      v.id = 1;
      g.vertices.push_back(v);
    }
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      emit(at(i, j), at(i + 1, j), at(i + 1, j + 1));
      emit(at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  g.batches.push_back({0, static_cast<GLsizei>(g.vertices.size()), false});
  return g;
}

const char* const kBareVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;
layout(location = 3) in uint id;
uniform mat4 projection;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_colour;
flat out uint v_id;
void main() {
  v_position = position;
  v_normal = normal;
  v_colour = colour;
  v_id = id;
  gl_Position = projection * vec4(position, 1.0);
}
)";

// Lambert, both faces lit alike (as servosim's); the id output only when asked.
const char* const kBareFragmentShader = R"(
in vec3 v_position;
in vec3 v_normal;
in vec3 v_colour;
flat in uint v_id;
uniform vec3 light_direction;
uniform float ambient;
layout(location = 0) out vec4 colour;
#if WITH_ID
layout(location = 1) out uint id;
#endif
void main() {
  vec3 n = normalize(v_normal);
  if (dot(n, v_position) > 0.0) n = -n;
  colour = vec4(v_colour * (ambient + (1.0 - ambient) * max(dot(n, -light_direction), 0.0)), 1.0);
#if WITH_ID
  id = v_id;
#endif
}
)";

[[noreturn]] void egl_fail(const std::string& what) { throw std::runtime_error("bare EGL: " + what); }

GLuint compile(GLenum type, const std::string& source) {
  const GLuint s = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(s, 1, &text, nullptr);
  glCompileShader(s);
  GLint ok = GL_FALSE;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    char log[1024] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    egl_fail(std::string("shader: ") + log);
  }
  return s;
}

GLuint renderbuffer(GLenum format, GLsizei samples, int w, int h, GLenum attachment) {
  GLuint rb = 0;
  glGenRenderbuffers(1, &rb);
  glBindRenderbuffer(GL_RENDERBUFFER, rb);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, format, w, h);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, attachment, GL_RENDERBUFFER, rb);
  return rb;
}

// The minimal program: one context, one framebuffer, the geometry uploaded once.
//  ColourOnly: RGB8 + DEPTH24, one pass, the colour read back.
//  All: RGB8 + R32UI ids + DEPTH32F, one pass to both colour outputs, the
//    three read back (depth as the raw [0, 1] floats).
//  ServosimLike: servosim's frame step by step (egl_renderer.cpp): a 4x MSAA
//    RGBA8 + DEPTH32F pass for the colour, resolved by a blit into a
//    single-sample RGBA8 + R32UI + DEPTH32F framebuffer, a second pass for
//    ids and depth, the three read back, depth to metres; for the stages.
class BareEgl {
 public:
  enum class Mode { ColourOnly, All, ServosimLike };

  BareEgl(Mode mode, const Geometry& geometry, const render::PinholeCamera& camera, const render::DrawList& list)
      : mode_(mode), w_(camera.width), h_(camera.height), batches_(geometry.batches), near_(camera.near),
        far_(camera.far) {
    // EGL 1.5: the Mesa surfaceless platform (the same display servosim's
    // renderer initializes: eglInitialize on it again is a no-op; it is
    // never terminated, as servosim's).
    display_ = eglGetPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    if (display_ == EGL_NO_DISPLAY || eglInitialize(display_, nullptr, nullptr) != EGL_TRUE)
      egl_fail("no surfaceless display");
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) egl_fail("no desktop OpenGL");
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                        EGL_NONE};
    EGLConfig config = nullptr;
    EGLint n = 0;
    if (eglChooseConfig(display_, config_attributes, &config, 1, &n) != EGL_TRUE || n < 1) egl_fail("no config");
    const EGLint context_attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                                         3,
                                         EGL_CONTEXT_MINOR_VERSION,
                                         3,
                                         EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                         EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                         EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, context_attributes);
    if (context_ == EGL_NO_CONTEXT) egl_fail("no OpenGL 3.3 core context");
    make_current();

    const bool with_id = mode != Mode::ColourOnly;
    const std::string fragment =
        std::string("#version 330 core\n#define WITH_ID ") + (with_id ? "1" : "0") + "\n" + kBareFragmentShader;
    program_ = glCreateProgram();
    const GLuint vs = compile(GL_VERTEX_SHADER, kBareVertexShader), fs = compile(GL_FRAGMENT_SHADER, fragment);
    glAttachShader(program_, vs);
    glAttachShader(program_, fs);
    glLinkProgram(program_);
    glDeleteShader(vs);
    glDeleteShader(fs);
    glUseProgram(program_);
    const double W = w_, H = h_, zn = camera.near, zf = camera.far;
    GLfloat P[16] = {};  // column-major: the pixel (i, j) centred on (u, v) = (i, j), row 0 first
    P[0] = static_cast<GLfloat>(2.0 * camera.fx / W);
    P[8] = static_cast<GLfloat>(2.0 * (camera.cx + 0.5) / W - 1.0);
    P[5] = static_cast<GLfloat>(2.0 * camera.fy / H);
    P[9] = static_cast<GLfloat>(2.0 * (camera.cy + 0.5) / H - 1.0);
    P[10] = static_cast<GLfloat>((zf + zn) / (zf - zn));
    P[14] = static_cast<GLfloat>(-2.0 * zf * zn / (zf - zn));
    P[11] = 1.0f;
    glUniformMatrix4fv(glGetUniformLocation(program_, "projection"), 1, GL_FALSE, P);
    const Vector3 light = camera.wMc.linear().transpose() * list.light.direction.normalized();
    glUniform3f(glGetUniformLocation(program_, "light_direction"), static_cast<GLfloat>(light.x()),
                static_cast<GLfloat>(light.y()), static_cast<GLfloat>(light.z()));
    glUniform1f(glGetUniformLocation(program_, "ambient"), static_cast<GLfloat>(list.light.ambient));
    for (int k = 0; k < 3; ++k) background_[k] = static_cast<GLfloat>(list.background[k]);

    glGenVertexArrays(1, &vao_);
    glBindVertexArray(vao_);
    glGenBuffers(1, &vbo_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(geometry.vertices.size() * sizeof(BareVertex)),
                 geometry.vertices.data(), GL_STATIC_DRAW);
    const auto stride = static_cast<GLsizei>(sizeof(BareVertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(BareVertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(BareVertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(BareVertex, colour)));
    glEnableVertexAttribArray(3);
    glVertexAttribIPointer(3, 1, GL_UNSIGNED_INT, stride, reinterpret_cast<void*>(offsetof(BareVertex, id)));

    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    if (mode == Mode::ColourOnly) {
      renderbuffer(GL_RGB8, 0, w_, h_, GL_COLOR_ATTACHMENT0);
      renderbuffer(GL_DEPTH_COMPONENT24, 0, w_, h_, GL_DEPTH_ATTACHMENT);
    } else {
      renderbuffer(mode == Mode::All ? GL_RGB8 : GL_RGBA8, 0, w_, h_, GL_COLOR_ATTACHMENT0);
      renderbuffer(GL_R32UI, 0, w_, h_, GL_COLOR_ATTACHMENT1);
      renderbuffer(GL_DEPTH_COMPONENT32F, 0, w_, h_, GL_DEPTH_ATTACHMENT);
      const GLenum both[2] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1};
      glDrawBuffers(2, both);
    }
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) egl_fail("incomplete framebuffer");
    if (mode == Mode::ServosimLike) {
      GLint max_samples = 1;
      glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
      samples_ = std::min<GLint>(4, max_samples);
      glGenFramebuffers(1, &ms_fbo_);
      glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
      renderbuffer(GL_RGBA8, samples_, w_, h_, GL_COLOR_ATTACHMENT0);
      renderbuffer(GL_DEPTH_COMPONENT32F, samples_, w_, h_, GL_DEPTH_ATTACHMENT);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) egl_fail("incomplete MSAA framebuffer");
    }
    glViewport(0, 0, w_, h_);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    colour_.resize(static_cast<std::size_t>(w_) * h_ * 3);
    ids_.resize(static_cast<std::size_t>(w_) * h_);
    depth_.resize(static_cast<std::size_t>(w_) * h_);
  }

  ~BareEgl() {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);  // frees its GL objects
  }
  BareEgl(const BareEgl&) = delete;
  BareEgl& operator=(const BareEgl&) = delete;

  // servosim's renderer releases its context after each frame: take ours back.
  void make_current() {
    if (eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_) != EGL_TRUE) egl_fail("eglMakeCurrent");
  }

  // One frame: draw, read back (the colour; in All mode the three).
  void frame() {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    clear(mode_ != Mode::ColourOnly);
    draw();
    read_colour();
    if (mode_ == Mode::All) {
      read_ids();
      read_depth();
    }
  }

  // servosim's frame in stages, each finished before the next is timed.
  struct Stages {
    double msaa_pass = 0, resolve = 0, id_depth_pass = 0, read_colour = 0, read_ids = 0, read_depth = 0,
           linearize = 0;
  };
  void servosim_like_frame(Stages& t) {
    auto lap = [last = Clock::now()](double& into) mutable {
      const auto now = Clock::now();
      into += std::chrono::duration<double>(now - last).count();
      last = now;
    };
    glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
    const GLfloat far_depth = 1.0f;
    glClearBufferfv(GL_COLOR, 0, background_);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);
    draw();
    glFinish();
    lap(t.msaa_pass);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
    const GLenum colour_only[2] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    glDrawBuffers(2, colour_only);
    glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glFinish();
    lap(t.resolve);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    const GLenum ids_only[2] = {GL_NONE, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, ids_only);
    const GLuint no_id[4] = {0, 0, 0, 0};
    glClearBufferuiv(GL_COLOR, 1, no_id);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);
    draw();
    glFinish();
    lap(t.id_depth_pass);
    read_colour();
    lap(t.read_colour);
    read_ids();
    lap(t.read_ids);
    read_depth();
    lap(t.read_depth);
    const float n = static_cast<float>(near_), f = static_cast<float>(far_);
    for (float& d : depth_)  // render::linear_depth, in double there
      d = d >= 1.0f ? std::numeric_limits<float>::infinity()
                    : static_cast<float>(2.0 * f * n / ((f + n) - (2.0 * d - 1.0) * (f - n)));
    lap(t.linearize);
  }

  const std::vector<std::uint8_t>& colour() const { return colour_; }

 private:
  void clear(bool with_id) {
    const GLfloat far_depth = 1.0f;
    glClearBufferfv(GL_COLOR, 0, background_);
    if (with_id) {
      const GLuint no_id[4] = {0, 0, 0, 0};
      glClearBufferuiv(GL_COLOR, 1, no_id);
    }
    glClearBufferfv(GL_DEPTH, 0, &far_depth);
  }

  // The surfaces, then each decal a step nearer in depth (as servosim's).
  void draw() {
    int step = 0;
    for (const Batch& b : batches_) {
      if (b.decal) {
        ++step;
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(-static_cast<GLfloat>(step) / 8.0f, -4.0f * static_cast<GLfloat>(step));
      } else {
        glDisable(GL_POLYGON_OFFSET_FILL);
      }
      glDrawArrays(GL_TRIANGLES, b.first, b.count);
    }
  }

  void read_colour() {
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w_, h_, GL_RGB, GL_UNSIGNED_BYTE, colour_.data());
  }
  void read_ids() {
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, w_, h_, GL_RED_INTEGER, GL_UNSIGNED_INT, ids_.data());
  }
  void read_depth() { glReadPixels(0, 0, w_, h_, GL_DEPTH_COMPONENT, GL_FLOAT, depth_.data()); }

  Mode mode_;
  int w_, h_;
  std::vector<Batch> batches_;
  double near_, far_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  GLuint program_ = 0, vao_ = 0, vbo_ = 0, fbo_ = 0, ms_fbo_ = 0;
  GLint samples_ = 0;
  GLfloat background_[4] = {0, 0, 0, 1};
  std::vector<std::uint8_t> colour_;
  std::vector<std::uint32_t> ids_;
  std::vector<float> depth_;
};

void frames_per_second(benchmark::State& state) {
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void bare(benchmark::State& state, BareEgl::Mode mode, const Geometry& g) {
  const SquareScene& s = square_scene();
  BareEgl egl(mode, g, s.camera, s.draw_list);
  egl.frame();  // untimed: llvmpipe compiles the shaders' variants at the first draw
  for (auto _ : state) egl.frame();
  benchmark::DoNotOptimize(egl.colour().data());
  frames_per_second(state);
  state.counters["triangles"] = static_cast<double>(g.triangles());
}

void BM_BareEgl_RenderReadback(benchmark::State& state) {
  const SquareScene& s = square_scene();
  bare(state, BareEgl::Mode::ColourOnly, triangulate(s.draw_list, s.camera.wMc));
}
BENCHMARK(BM_BareEgl_RenderReadback)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_BareEgl_RenderReadbackAll(benchmark::State& state) {
  const SquareScene& s = square_scene();
  bare(state, BareEgl::Mode::All, triangulate(s.draw_list, s.camera.wMc));
}
BENCHMARK(BM_BareEgl_RenderReadbackAll)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_BareEgl_10kTriangles(benchmark::State& state) { bare(state, BareEgl::Mode::ColourOnly, sheet_10k()); }
BENCHMARK(BM_BareEgl_10kTriangles)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// ------------------------------------------------------------- servosim --

void BM_Servosim_RenderReadback(benchmark::State& state) {
  const SquareScene& s = square_scene();
  const auto renderer = render::make_egl_renderer();
  render::Frame frame;
  renderer->render(s.draw_list, s.camera, frame);  // untimed: the first draw compiles the shaders
  for (auto _ : state) renderer->render(s.draw_list, s.camera, frame);
  benchmark::DoNotOptimize(frame.colour.pixels.data());
  frames_per_second(state);
  state.counters["objects"] = static_cast<double>(s.draw_list.objects.size());
}
BENCHMARK(BM_Servosim_RenderReadback)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

vision::ColourView view_of(const render::Frame& f) {
  return {f.colour.width, f.colour.height, f.colour.stride, f.colour.pixels.data()};
}

// What a rendered camera_points measurement does with one image
// (rendered_points.hpp's DotTracker, no noise): the dots, matched to the
// predicted points within the gate (15 px, at most half the distance
// between two predictions).
std::size_t extract(const render::Frame& frame, const std::vector<Eigen::Vector2d>& predicted) {
  vision::DotOptions options;  // threshold -1 (automatic), min_area 4: the plugin's defaults
  const std::vector<vision::Dot> dots = vision::find_dots(view_of(frame), options);
  double gate = 15.0;
  for (std::size_t i = 0; i < predicted.size(); ++i)
    for (std::size_t j = i + 1; j < predicted.size(); ++j)
      gate = std::min(gate, 0.5 * (predicted[i] - predicted[j]).norm());
  std::size_t matched = 0;
  for (const auto& m : vision::match_dots(predicted, dots, gate)) matched += m.has_value();
  return matched;
}

void BM_Servosim_RenderReadbackExtract(benchmark::State& state) {
  const SquareScene& s = square_scene();
  const auto renderer = render::make_egl_renderer();
  render::Frame frame;
  std::size_t matched = 0;
  renderer->render(s.draw_list, s.camera, frame);  // untimed: the first draw compiles the shaders
  for (auto _ : state) {
    renderer->render(s.draw_list, s.camera, frame);
    matched = extract(frame, s.predicted);
  }
  if (matched != s.predicted.size()) state.SkipWithError("not every dot was found");
  frames_per_second(state);
  state.counters["dots"] = static_cast<double>(matched);
}
BENCHMARK(BM_Servosim_RenderReadbackExtract)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_RenderedRun_RealTimeFactor(benchmark::State& state) {
  scene::Scene s = scene::load_scene(kScene);
  test::set_sensor_param(s, "mode", "rendered");
  const loader::PluginRegistry registry = host::registry_for(s);
  {  // untimed: the thread's renderer (a run's) created and its shaders compiled, as after a first run
    render::Frame frame;
    host::thread_renderer().render(square_scene().draw_list, square_scene().camera, frame);
  }
  long iterations = 0;
  std::string reason;
  for (auto _ : state) {
    state.PauseTiming();  // set-up (plugins, the model) is not the run
    host::Simulation sim(s, registry);
    state.ResumeTiming();
    while (sim.step()) {
    }
    iterations += static_cast<long>(sim.result().log.num_rows());
    reason = sim.result().summary.reason;
  }
  if (reason != "converged") state.SkipWithError(("the rendered run did not converge: " + reason).c_str());
  const double period = s.timing.control_period;
  state.counters["iterations/s"] = benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kIsRate);
  state.counters["x_real_time"] = benchmark::Counter(static_cast<double>(iterations) * period,
                                                     benchmark::Counter::kIsRate);  // simulated s per wall s
  state.counters["iterations/run"] = static_cast<double>(iterations) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RenderedRun_RealTimeFactor)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// --------------------------------------------------------------- stages --

// servosim's GL work for one frame, stage by stage (a bare copy of
// egl_renderer.cpp's sequence, a glFinish after each GPU stage), in ms a frame.
void BM_Stages_ServosimFrame(benchmark::State& state) {
  const SquareScene& s = square_scene();
  BareEgl egl(BareEgl::Mode::ServosimLike, triangulate(s.draw_list, s.camera.wMc), s.camera, s.draw_list);
  BareEgl::Stages t;
  egl.servosim_like_frame(t);  // untimed: the first draw compiles the shaders
  t = BareEgl::Stages{};
  for (auto _ : state) egl.servosim_like_frame(t);
  const double ms = 1e3 / static_cast<double>(state.iterations());
  state.counters["msaa_pass_ms"] = t.msaa_pass * ms;
  state.counters["resolve_ms"] = t.resolve * ms;
  state.counters["id_depth_pass_ms"] = t.id_depth_pass * ms;
  state.counters["read_rgb_ms"] = t.read_colour * ms;
  state.counters["read_ids_ms"] = t.read_ids * ms;
  state.counters["read_depth_ms"] = t.read_depth * ms;
  state.counters["to_metres_ms"] = t.linearize * ms;
}
BENCHMARK(BM_Stages_ServosimFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// The DrawList of the world (host::draw_list: what CameraImages builds before each render).
void BM_Stages_DrawList(benchmark::State& state) {
  const SquareScene& s = square_scene();
  for (auto _ : state) benchmark::DoNotOptimize(host::draw_list(*s.world, s.model->scene()));
}
BENCHMARK(BM_Stages_DrawList)->Unit(benchmark::kMicrosecond)->UseRealTime();

// The CPU triangulation (this file's copy of servosim's), per frame in servosim.
void BM_Stages_Triangulate(benchmark::State& state) {
  const SquareScene& s = square_scene();
  for (auto _ : state) benchmark::DoNotOptimize(triangulate(s.draw_list, s.camera.wMc));
}
BENCHMARK(BM_Stages_Triangulate)->Unit(benchmark::kMicrosecond)->UseRealTime();

const render::Frame& servosim_frame() {
  static const render::Frame f = [] {
    render::Frame frame;
    render::make_egl_renderer()->render(square_scene().draw_list, square_scene().camera, frame);
    return frame;
  }();
  return f;
}

void BM_Stages_DarkThreshold(benchmark::State& state) {
  const render::Frame& f = servosim_frame();
  for (auto _ : state) benchmark::DoNotOptimize(vision::dark_threshold(view_of(f)));
}
BENCHMARK(BM_Stages_DarkThreshold)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Stages_FindDots(benchmark::State& state) {
  const render::Frame& f = servosim_frame();
  for (auto _ : state) benchmark::DoNotOptimize(vision::find_dots(view_of(f)));
}
BENCHMARK(BM_Stages_FindDots)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Stages_FindDotsFixedThreshold(benchmark::State& state) {
  const render::Frame& f = servosim_frame();
  vision::DotOptions options;
  options.threshold = vision::dark_threshold(view_of(f));  // computed once: find_dots without Otsu
  for (auto _ : state) benchmark::DoNotOptimize(vision::find_dots(view_of(f), options));
}
BENCHMARK(BM_Stages_FindDotsFixedThreshold)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Stages_ExtractAndMatch(benchmark::State& state) {
  const render::Frame& f = servosim_frame();
  std::size_t matched = 0;
  for (auto _ : state) matched = extract(f, square_scene().predicted);
  state.counters["dots"] = static_cast<double>(matched);
}
BENCHMARK(BM_Stages_ExtractAndMatch)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // UseRealTime and MeasureProcessCPUTime suffix the names the reporter sees.
  const std::string t = "/process_time/real_time";
  const std::vector<servosim::bench::RatioPair> pairs = {
      {"bare EGL: render + colour read-back", "BM_Servosim_RenderReadback" + t, "BM_BareEgl_RenderReadback" + t,
       "frames/s"},
      {"bare EGL (colour+depth+ids): the same", "BM_Servosim_RenderReadback" + t,
       "BM_BareEgl_RenderReadbackAll" + t, "frames/s"},
      {"bare EGL: render, read-back + find_dots", "BM_Servosim_RenderReadbackExtract" + t,
       "BM_BareEgl_RenderReadback" + t, "frames/s"}};
  return servosim::bench::run_with_ratios(argc, argv, pairs);
}
