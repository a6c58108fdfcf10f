// The EGL backend: Mesa's surfaceless platform, an OpenGL 3.3 core context,
// two framebuffer objects: one sampled at pixel centres, with segmentation
// (R32UI), a float depth buffer and the colour resolved into it; one
// multisampled for the colour only, so that edges are anti-aliased and a
// dot's grey-level centroid is sub-pixel, while ids and depths stay exact.
// A camera with lens distortion is drawn on an undistorted canvas and
// resampled (lens_map.hpp); textures are uploaded once per Texture.
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

#include "lens_map.hpp"
#include "servosim/render/distortion.hpp"
#include "servosim/render/projection.hpp"
#include "servosim/render/renderer.hpp"
#include "triangles.hpp"

namespace servosim::render {
namespace {

// Colour samples per pixel (llvmpipe offers 4): a dot edge's grey levels.
constexpr GLint kColourSamples = 4;

// Lens maps kept per renderer (one per distorted camera it renders in turn).
constexpr std::size_t kLensMaps = 8;

[[noreturn]] void cannot_start(const std::string& why) { throw RenderError("EGL could not start: " + why); }

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = std::strstr(list, name); p != nullptr; p = std::strstr(p + n, name)) {
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  }
  return false;
}

// The surfaceless display, one per process, initialized by the first
// renderer and never terminated: eglTerminate would end it for every other
// renderer, and it unloads Mesa's driver, whose remaining allocations
// LeakSanitizer then reports as leaks.
EGLDisplay surfaceless_display() {
  static std::mutex mutex;
  static EGLDisplay display = EGL_NO_DISPLAY;
  const std::lock_guard<std::mutex> lock(mutex);
  if (display != EGL_NO_DISPLAY) return display;
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!has_extension(client, "EGL_MESA_platform_surfaceless") || get_platform_display == nullptr)
    cannot_start("no surfaceless platform (is libegl-mesa0 / libgl1-mesa-dri installed?)");
  const EGLDisplay d = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (d == EGL_NO_DISPLAY) cannot_start("no surfaceless display (is libgl1-mesa-dri installed?)");
  if (eglInitialize(d, nullptr, nullptr) != EGL_TRUE)
    cannot_start("the surfaceless display did not initialize (is libgl1-mesa-dri installed?)");
  display = d;
  return display;
}

// The context current on this thread for one scope (contexts are thread-affine).
class CurrentContext {
 public:
  CurrentContext(EGLDisplay display, EGLContext context) : display_(display) {
    if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE)
      throw RenderError(
          "the renderer's OpenGL context could not be made current on this thread "
          "(is another thread rendering with it?)");
  }
  ~CurrentContext() { eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }
  CurrentContext(const CurrentContext&) = delete;
  CurrentContext& operator=(const CurrentContext&) = delete;

 private:
  EGLDisplay display_;
};

const char* const kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 colour;
layout(location = 3) in uint id;
layout(location = 4) in vec2 uv;
uniform mat4 projection;
out vec3 v_position;
out vec3 v_normal;
out vec3 v_colour;
out vec2 v_uv;
flat out uint v_id;
void main() {
  v_position = position;
  v_normal = normal;
  v_colour = colour;
  v_uv = uv;
  v_id = id;
  gl_Position = projection * vec4(position, 1.0);
}
)";

// Lambert, both faces alike: the normal is turned towards the camera. A
// texture, when one is bound, is the surface's colour.
const char* const kFragmentShader = R"(#version 330 core
in vec3 v_position;
in vec3 v_normal;
in vec3 v_colour;
in vec2 v_uv;
flat in uint v_id;
uniform vec3 light_direction;
uniform float ambient;
uniform int textured;
uniform sampler2D surface;
layout(location = 0) out vec4 colour;
layout(location = 1) out uint id;
void main() {
  vec3 n = normalize(v_normal);
  if (dot(n, v_position) > 0.0) n = -n;
  float lambert = ambient + (1.0 - ambient) * max(dot(n, -light_direction), 0.0);
  vec3 texel = texture(surface, v_uv).rgb;  // outside the branch: its derivatives pick the mipmap level
  vec3 albedo = textured != 0 ? texel : v_colour;
  colour = vec4(albedo * lambert, 1.0);
  id = v_id;
}
)";

GLuint compile(GLenum type, const char* source) {
  const GLuint shader = glCreateShader(type);
  glShaderSource(shader, 1, &source, nullptr);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    glDeleteShader(shader);
    throw RenderError("the renderer's shaders did not compile on this OpenGL (a servosim bug)");
  }
  return shader;
}

class EglRenderer final : public Renderer {
 public:
  EglRenderer() : display_(surfaceless_display()) {
    const EGLDisplay display = display_;
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) cannot_start("the surfaceless display has no desktop OpenGL");
    // Surfaceless configs are pbuffer ones (eglChooseConfig would ask for windows).
    const EGLint config_attributes[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                        EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    if (eglChooseConfig(display, config_attributes, &config, 1, &configs) != EGL_TRUE || configs < 1)
      cannot_start("the surfaceless display offers no OpenGL configuration");
    const EGLint context_attributes[] = {
        EGL_CONTEXT_MAJOR_VERSION,           3,       EGL_CONTEXT_MINOR_VERSION, 3, EGL_CONTEXT_OPENGL_PROFILE_MASK,
        EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attributes);
    if (context_ == EGL_NO_CONTEXT) cannot_start("no OpenGL 3.3 core context (Mesa's llvmpipe gives one)");
    try {
      const CurrentContext current(display, context_);
      create_program();
      glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_framebuffer_side_);
      glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_texture_side_);
    } catch (...) {
      eglDestroyContext(display, context_);
      throw;
    }
  }

  // Destroying the context frees its GL objects.
  ~EglRenderer() override { eglDestroyContext(display_, context_); }

  EglRenderer(const EglRenderer&) = delete;
  EglRenderer& operator=(const EglRenderer&) = delete;

  void render(const DrawList& scene, const PinholeCamera& camera, Frame& frame) override {
    check_camera(camera);
    if (!(scene.light.direction.norm() > 0.0)) throw RenderError("light: the direction must not be zero");
    if (!has_distortion(camera.distortion)) {
      draw_pinhole(scene, camera, frame);
      return;
    }
    const LensMap& map = lens_map(camera);
    PinholeCamera canvas = map.canvas;
    canvas.wMc = camera.wMc;
    canvas.near = camera.near;
    canvas.far = camera.far;
    draw_pinhole(scene, canvas, canvas_frame_);
    resample(map, canvas_frame_, scene.background, frame);
  }

 private:
  // Textured surfaces are drawn one object at a time, each with its texture bound.
  struct TexturedBatch {
    std::size_t end;  // one past its last vertex
    GLuint texture, sampler;
  };

  void draw_pinhole(const DrawList& scene, const PinholeCamera& camera, Frame& frame) {
    // Untextured surfaces first, then the textured ones, then the decals
    // over them in list order.
    vertices_.clear();
    const Pose cMw = camera.wMc.inverse();
    for (const Object& object : scene.objects) {
      if (!is_decal(object.geometry) && !is_textured(object)) append_triangles(object, cMw * object.wMo, vertices_);
    }
    const std::size_t surface_vertices = vertices_.size();
    std::vector<std::pair<const Object*, std::size_t>> textured;  // and one past its last vertex
    for (const Object& object : scene.objects) {
      if (is_textured(object)) {
        append_triangles(object, cMw * object.wMo, vertices_);
        textured.emplace_back(&object, vertices_.size());
      }
    }
    std::vector<std::size_t> decal_ends;
    for (const Object& object : scene.objects) {
      if (is_decal(object.geometry)) {
        append_triangles(object, cMw * object.wMo, vertices_);
        decal_ends.push_back(vertices_.size());
      }
    }

    const CurrentContext current(display_, context_);
    std::vector<TexturedBatch> batches;
    if (!textured.empty() || !gl_textures_.empty()) {
      forget_expired_textures();
      for (const auto& [object, end] : textured) {
        const TextureWrap wrap = texture_wrap(*object);
        batches.push_back({end, gl_texture(*object), samplers_[(wrap.repeat_u ? 1 : 0) + (wrap.repeat_v ? 2 : 0)]});
      }
    }
    ensure_framebuffers(camera.width, camera.height);
    glViewport(0, 0, camera.width, camera.height);
    glUseProgram(program_);
    const Eigen::Matrix4f projection = gl_projection(camera).cast<float>();
    glUniformMatrix4fv(u_projection_, 1, GL_FALSE, projection.data());  // Eigen's default: column-major, as GL
    const Eigen::Vector3f light = (cMw.linear() * scene.light.direction.normalized()).cast<float>();
    glUniform3fv(u_light_, 1, light.data());
    glUniform1f(u_ambient_, static_cast<GLfloat>(scene.light.ambient));

    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices_.size() * sizeof(Vertex)), vertices_.data(),
                 GL_STREAM_DRAW);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    const GLfloat background[4] = {static_cast<GLfloat>(scene.background[0]), static_cast<GLfloat>(scene.background[1]),
                                   static_cast<GLfloat>(scene.background[2]), 1.0f};
    const GLfloat far_depth = 1.0f;

    // Colour, multisampled, then resolved into fbo_'s colour attachment.
    glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
    glClearBufferfv(GL_COLOR, 0, background);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);
    draw(surface_vertices, batches, decal_ends);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo_);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, fbo_);
    const GLenum colour_only[2] = {GL_COLOR_ATTACHMENT0, GL_NONE};
    glDrawBuffers(2, colour_only);
    glBlitFramebuffer(0, 0, camera.width, camera.height, 0, 0, camera.width, camera.height, GL_COLOR_BUFFER_BIT,
                      GL_NEAREST);

    // Segmentation and depth, at pixel centres.
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    const GLenum ids_only[2] = {GL_NONE, GL_COLOR_ATTACHMENT1};
    glDrawBuffers(2, ids_only);
    const GLuint no_id[4] = {0, 0, 0, 0};
    glClearBufferuiv(GL_COLOR, 1, no_id);
    glClearBufferfv(GL_DEPTH, 0, &far_depth);
    draw(surface_vertices, batches, decal_ends);

    read_back(camera, frame);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }

  void draw(std::size_t surface_vertices, const std::vector<TexturedBatch>& batches,
            const std::vector<std::size_t>& decal_ends) {
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(surface_vertices));
    std::size_t first = surface_vertices;
    if (!batches.empty()) {
      glUniform1i(u_textured_, 1);
      glActiveTexture(GL_TEXTURE0);
      for (const TexturedBatch& batch : batches) {
        glBindTexture(GL_TEXTURE_2D, batch.texture);
        glBindSampler(0, batch.sampler);
        glDrawArrays(GL_TRIANGLES, static_cast<GLint>(first), static_cast<GLsizei>(batch.end - first));
        first = batch.end;
      }
      glBindTexture(GL_TEXTURE_2D, 0);
      glBindSampler(0, 0);
      glUniform1i(u_textured_, 0);
    }
    // Each decal a step nearer in depth only, so that a coplanar one wins
    // without moving in the image. A step: ~1e-5 m at 1 m, plus 1/8 of the
    // depth's change across a pixel (none on a decal facing the camera).
    glEnable(GL_POLYGON_OFFSET_FILL);
    std::size_t begin = first;
    for (std::size_t k = 0; k < decal_ends.size(); ++k) {
      const auto step = static_cast<GLfloat>(k + 1);
      glPolygonOffset(-step / 8.0f, -4.0f * step);
      glDrawArrays(GL_TRIANGLES, static_cast<GLint>(begin), static_cast<GLsizei>(decal_ends[k] - begin));
      begin = decal_ends[k];
    }
  }

  static GLuint link(const char* vertex, const char* fragment) {
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, fragment);
    const GLuint program = glCreateProgram();
    glAttachShader(program, vs);
    glAttachShader(program, fs);
    glLinkProgram(program);
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = GL_FALSE;
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (ok != GL_TRUE) {
      glDeleteProgram(program);
      throw RenderError("the renderer's shaders did not link on this OpenGL (a servosim bug)");
    }
    return program;
  }

  void create_program() {
    program_ = link(kVertexShader, kFragmentShader);
    u_projection_ = glGetUniformLocation(program_, "projection");
    u_light_ = glGetUniformLocation(program_, "light_direction");
    u_ambient_ = glGetUniformLocation(program_, "ambient");
    u_textured_ = glGetUniformLocation(program_, "textured");
    glUseProgram(program_);
    glUniform1i(u_textured_, 0);
    glUniform1i(glGetUniformLocation(program_, "surface"), 0);  // texture unit 0

    // Samplers by wrap: index (repeat u ? 1 : 0) + (repeat v ? 2 : 0); trilinear.
    glGenSamplers(4, samplers_);
    for (int k = 0; k < 4; ++k) {
      glSamplerParameteri(samplers_[k], GL_TEXTURE_WRAP_S, (k & 1) != 0 ? GL_REPEAT : GL_CLAMP_TO_EDGE);
      glSamplerParameteri(samplers_[k], GL_TEXTURE_WRAP_T, (k & 2) != 0 ? GL_REPEAT : GL_CLAMP_TO_EDGE);
      glSamplerParameteri(samplers_[k], GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glSamplerParameteri(samplers_[k], GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    }

    glGenVertexArrays(1, &vao_);
    glGenBuffers(1, &vbo_);
    glBindVertexArray(vao_);
    glBindBuffer(GL_ARRAY_BUFFER, vbo_);
    const auto stride = static_cast<GLsizei>(sizeof(Vertex));
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, position)));
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, normal)));
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, colour)));
    glEnableVertexAttribArray(3);
    glVertexAttribIPointer(3, 1, GL_UNSIGNED_INT, stride, reinterpret_cast<void*>(offsetof(Vertex, id)));
    glEnableVertexAttribArray(4);
    glVertexAttribPointer(4, 2, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(offsetof(Vertex, uv)));
  }

  // The map of a distorted camera, made on first use and kept (the last kLensMaps).
  const LensMap& lens_map(const PinholeCamera& camera) {
    for (const LensMap& map : lens_maps_)
      if (map.fits(camera)) return map;
    if (lens_maps_.size() >= kLensMaps) lens_maps_.erase(lens_maps_.begin());
    lens_maps_.push_back(make_lens_map(camera, max_framebuffer_side_));
    return lens_maps_.back();
  }

  // The OpenGL texture of an object's Texture, uploaded on first use.
  GLuint gl_texture(const Object& object) {
    const Texture* key = object.texture.get();
    auto found = gl_textures_.find(key);
    if (found != gl_textures_.end()) return found->second.name;
    const Texture& t = *object.texture;
    if (t.width > max_texture_side_ || t.height > max_texture_side_)
      throw RenderError("object id " + std::to_string(object.id) + ": its texture of " + std::to_string(t.width) +
                        " x " + std::to_string(t.height) + " px is larger than this OpenGL's " +
                        std::to_string(max_texture_side_) + " px a side");
    GLuint name = 0;
    glGenTextures(1, &name);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, name);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Row 0, the image's top, is t = 0: the shapes' v runs down the image.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, t.width, t.height, 0, GL_RGB, GL_UNSIGNED_BYTE, t.rgb.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, 0);
    gl_textures_.emplace(key, GlTexture{object.texture, name});
    return name;
  }

  // A Texture no longer shared by anyone: its GL texture goes (and its
  // address, if reused, is a new Texture).
  void forget_expired_textures() {
    for (auto it = gl_textures_.begin(); it != gl_textures_.end();) {
      if (it->second.source.expired()) {
        glDeleteTextures(1, &it->second.name);
        it = gl_textures_.erase(it);
      } else {
        ++it;
      }
    }
  }

  // The framebuffers follow the camera's size, made again only when it changes.
  void ensure_framebuffers(int width, int height) {
    if (fbo_ != 0 && width == fbo_width_ && height == fbo_height_) return;
    delete_framebuffers();
    GLint max_samples = 1;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    const GLsizei samples = std::min<GLint>(kColourSamples, max_samples);
    glGenFramebuffers(1, &fbo_);
    glGenFramebuffers(1, &ms_fbo_);
    glGenRenderbuffers(5, renderbuffers_);
    struct Attachment {
      GLuint fbo;
      GLenum point, format;
      GLsizei samples;
    };
    const Attachment attachments[5] = {{fbo_, GL_COLOR_ATTACHMENT0, GL_RGBA8, 0},
                                       {fbo_, GL_COLOR_ATTACHMENT1, GL_R32UI, 0},
                                       {fbo_, GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT32F, 0},
                                       {ms_fbo_, GL_COLOR_ATTACHMENT0, GL_RGBA8, samples},
                                       {ms_fbo_, GL_DEPTH_ATTACHMENT, GL_DEPTH_COMPONENT32F, samples}};
    bool complete = true;
    for (int k = 0; k < 5; ++k) {
      const Attachment& a = attachments[k];
      glBindFramebuffer(GL_FRAMEBUFFER, a.fbo);
      glBindRenderbuffer(GL_RENDERBUFFER, renderbuffers_[k]);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, a.samples, a.format, width, height);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, a.point, GL_RENDERBUFFER, renderbuffers_[k]);
      if (k == 2 || k == 4) complete &= glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    }
    if (!complete) {
      delete_framebuffers();
      throw RenderError("the renderer could not make a " + std::to_string(width) + " x " + std::to_string(height) +
                        " framebuffer (too large for this OpenGL?)");
    }
    fbo_width_ = width;
    fbo_height_ = height;
  }

  void delete_framebuffers() {
    if (fbo_ == 0) return;
    glDeleteFramebuffers(1, &fbo_);
    glDeleteFramebuffers(1, &ms_fbo_);
    glDeleteRenderbuffers(5, renderbuffers_);
    fbo_ = ms_fbo_ = 0;
  }

  // Rows come bottom-up in GL's window terms, which gl_projection() made v = 0 first.
  void read_back(const PinholeCamera& camera, Frame& frame) {
    const int w = camera.width, h = camera.height;
    frame.reshape(w, h);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, frame.colour.pixels.data());
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, w, h, GL_RED_INTEGER, GL_UNSIGNED_INT, frame.segmentation.pixels.data());
    glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, frame.depth.pixels.data());
    for (float& d : frame.depth.pixels) {
      d = d >= 1.0f ? std::numeric_limits<float>::infinity()
                    : static_cast<float>(linear_depth(d, camera.near, camera.far));
    }
  }

  EGLDisplay display_;
  EGLContext context_ = EGL_NO_CONTEXT;
  GLuint program_ = 0, vao_ = 0, vbo_ = 0, fbo_ = 0, ms_fbo_ = 0;
  GLuint renderbuffers_[5] = {0, 0, 0, 0, 0};
  int fbo_width_ = 0, fbo_height_ = 0;
  GLint u_projection_ = -1, u_light_ = -1, u_ambient_ = -1, u_textured_ = -1;
  GLuint samplers_[4] = {0, 0, 0, 0};
  GLint max_framebuffer_side_ = 0, max_texture_side_ = 0;
  std::vector<Vertex> vertices_;  // kept: its capacity serves the next frame
  struct GlTexture {
    std::weak_ptr<const Texture> source;
    GLuint name;
  };
  std::unordered_map<const Texture*, GlTexture> gl_textures_;
  std::vector<LensMap> lens_maps_;
  Frame canvas_frame_;  // a distorted camera's undistorted canvas
};

}  // namespace

std::unique_ptr<Renderer> make_egl_renderer() { return std::make_unique<EglRenderer>(); }

}  // namespace servosim::render
