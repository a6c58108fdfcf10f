#include "servosim/host/host_services.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "servosim/host/camera_images.hpp"
#include "servosim/render/renderer.hpp"
#include "servosim/world/world.hpp"

namespace servosim::host {

namespace {

const InstanceServices* services_of(void* context) { return static_cast<const InstanceServices*>(context); }

bool finite3(const double v[3]) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// Writes `value` into the plugin's struct `out` only as far as out->struct_size
// reaches (plugin_abi.h: the host writes only what fits).
template <typename T>
void write_fitting(const T& value, T* out) {
  const std::size_t n = std::min<std::size_t>(out->struct_size, sizeof(T));
  const uint32_t size = out->struct_size;
  std::memcpy(static_cast<void*>(out), &value, n);
  out->struct_size = size;
}

double time_service(void* ctx) noexcept {
  const InstanceServices* s = services_of(ctx);
  return s != nullptr && s->world().time != nullptr ? *s->world().time : 0.0;
}

void log_service(void* ctx, int32_t level, const char* message) noexcept {
  const InstanceServices* s = services_of(ctx);
  if (s == nullptr || message == nullptr || level < SERVOSIM_LOG_WARNING || s->world().messages == nullptr) return;
  const ServiceWorld& w = s->world();
  if (w.messages->size() >= w.max_messages) {
    if (w.dropped_messages != nullptr) ++*w.dropped_messages;
    return;
  }
  try {
    // Cut to a sane length: a plugin's message is shown to the user.
    constexpr std::size_t kMaxLength = 2000;
    const std::size_t n = strnlen(message, kMaxLength + 1);
    std::string text(message, std::min(n, kMaxLength));
    if (n > kMaxLength) text += "...";
    w.messages->push_back(std::move(text));
  } catch (...) {  // out of memory: drop the message, never throw into the plugin
    if (w.dropped_messages != nullptr) ++*w.dropped_messages;
  }
}

servosim_status frame_pose_service(void* ctx, const char* frame, int32_t at, double out[12]) noexcept {
  const InstanceServices* s = services_of(ctx);
  if (s == nullptr || out == nullptr || (at != SERVOSIM_AT_CURRENT && at != SERVOSIM_AT_DESIRED))
    return SERVOSIM_BAD_PARAMETER;
  try {
    const world::World& world = *s->world().world;
    const int i = frame == nullptr ? s->frame() : world.frame_index(frame);
    if (i < 0) return SERVOSIM_BAD_PARAMETER;
    const Pose& M = at == SERVOSIM_AT_DESIRED ? world.wMf_desired(i) : world.wMf(i);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) out[4 * r + c] = M.linear()(r, c);
      out[4 * r + 3] = M.translation()(r);
    }
    return SERVOSIM_OK;
  } catch (...) {
    return SERVOSIM_ERROR;
  }
}

servosim_status target_geometry_service(void* ctx, const char* name, servosim_geometry* out) noexcept {
  const InstanceServices* s = services_of(ctx);
  if (s == nullptr || name == nullptr || out == nullptr || out->struct_size < SERVOSIM_FIELD_END(servosim_geometry, kind))
    return SERVOSIM_BAD_PARAMETER;
  try {
    const scene::Target* t = s->world().scene->find_target(name);
    if (t == nullptr) return SERVOSIM_BAD_PARAMETER;
    using Kind = scene::Target::Kind;
    servosim_geometry g{};
    g.struct_size = sizeof g;
    g.kind = t->kind == Kind::Points     ? SERVOSIM_GEOMETRY_POINTS
             : t->kind == Kind::Segments ? SERVOSIM_GEOMETRY_SEGMENTS
             : t->kind == Kind::Polygon  ? SERVOSIM_GEOMETRY_POLYGON
                                         : SERVOSIM_GEOMETRY_SPHERE;
    const int n = static_cast<int>(t->points.size());
    g.count = t->kind == Kind::Segments ? n / 2 : n;
    g.xyz = t->points.empty() ? nullptr : t->points.front().data();  // Vector3 is 3 packed doubles
    g.radius = t->radius;
    g.body = t->body.c_str();
    g.segmentation_id =
        target_segmentation_id(*s->world().world, *s->world().scene, static_cast<std::size_t>(t - s->world().scene->targets.data()));
    s->note_observed(t->body);
    write_fitting(g, out);
    return SERVOSIM_OK;
  } catch (...) {
    return SERVOSIM_ERROR;
  }
}

servosim_status camera_model_service(void* ctx, const char* name, int32_t truth, servosim_camera_model* out) noexcept {
  const InstanceServices* s = services_of(ctx);
  if (s == nullptr || out == nullptr || out->struct_size < sizeof(uint32_t)) return SERVOSIM_BAD_PARAMETER;
  try {
    const scene::Camera* c = s->world().scene->find_camera(name == nullptr ? s->frame_name() : std::string(name));
    if (c == nullptr) return SERVOSIM_BAD_PARAMETER;  // not a camera (e.g. a rangefinder's body)
    const scene::CameraIntrinsics& K = truth != 0 ? c->intrinsics : c->model_intrinsics;
    servosim_camera_model m{};
    m.struct_size = sizeof m;
    m.width = K.width;
    m.height = K.height;
    m.fx = K.fx;
    m.fy = K.fy;
    m.cx = K.cx;
    m.cy = K.cy;
    for (std::size_t i = 0; i < 5; ++i) m.distortion[i] = K.distortion[i];
    write_fitting(m, out);
    return SERVOSIM_OK;
  } catch (...) {
    return SERVOSIM_ERROR;
  }
}

servosim_status cast_ray_service(void* ctx, const servosim_ray* ray, servosim_ray_hit* out) noexcept {
  const InstanceServices* s = services_of(ctx);
  if (s == nullptr || ray == nullptr || out == nullptr ||
      ray->struct_size < SERVOSIM_FIELD_END(servosim_ray, max_distance) ||
      out->struct_size < SERVOSIM_FIELD_END(servosim_ray_hit, distance))
    return SERVOSIM_BAD_PARAMETER;
  if (!finite3(ray->origin) || !finite3(ray->direction) || !std::isfinite(ray->max_distance) ||
      !(ray->max_distance > 0.0))
    return SERVOSIM_BAD_PARAMETER;
  const Vector3 d(ray->direction[0], ray->direction[1], ray->direction[2]);
  const double norm = d.norm();
  if (!(norm > 0.0) || !std::isfinite(norm)) return SERVOSIM_BAD_PARAMETER;
  try {
    const auto hit = s->world().world->cast_ray(Vector3(ray->origin[0], ray->origin[1], ray->origin[2]), d / norm,
                                                ray->max_distance);
    if (!hit) return SERVOSIM_FEATURE_LOST;
    servosim_ray_hit h{};
    h.struct_size = sizeof h;
    h.distance = hit->distance;
    for (int i = 0; i < 3; ++i) h.normal[i] = hit->normal(i);
    write_fitting(h, out);
    return SERVOSIM_OK;
  } catch (...) {
    return SERVOSIM_ERROR;
  }
}

// Says why a render failed, once per run, among the run's messages (the
// plugin sees SERVOSIM_ERROR only).
void note_render_failure(const ServiceWorld& w, const std::string& why) {
  if (w.messages == nullptr) return;
  const std::string text = "rendering failed: " + why;
  for (const std::string& m : *w.messages)
    if (m == text) return;
  if (w.messages->size() < w.max_messages) w.messages->push_back(text);
}

servosim_status camera_image_service(void* ctx, const char* name, int32_t at, servosim_camera_image* out) noexcept {
  const InstanceServices* s = services_of(ctx);
  if (s == nullptr || out == nullptr || out->struct_size < SERVOSIM_FIELD_END(servosim_camera_image, segmentation_stride) ||
      (at != SERVOSIM_AT_CURRENT && at != SERVOSIM_AT_DESIRED))
    return SERVOSIM_BAD_PARAMETER;
  try {
    const scene::Scene& scene = *s->world().scene;
    const scene::Camera* c = scene.find_camera(name == nullptr ? s->frame_name() : std::string(name));
    if (c == nullptr) return SERVOSIM_BAD_PARAMETER;
    if (s->world().images == nullptr) return SERVOSIM_ERROR;
    const render::Frame& f = s->world().images->frame(static_cast<std::size_t>(c - scene.cameras.data()),
                                                      at == SERVOSIM_AT_DESIRED ? Configuration::Desired
                                                                                : Configuration::Current);
    servosim_camera_image im{};
    im.struct_size = sizeof im;
    im.width = f.colour.width;
    im.height = f.colour.height;
    im.colour_format = SERVOSIM_PIXEL_RGB8;
    im.colour = f.colour.pixels.data();
    im.colour_stride = static_cast<int64_t>(f.colour.stride);
    im.depth_format = SERVOSIM_PIXEL_DEPTH_F32;
    im.depth = f.depth.pixels.data();
    im.depth_stride = static_cast<int64_t>(f.depth.stride * sizeof(float));
    im.segmentation_format = SERVOSIM_PIXEL_ID_U32;
    im.segmentation = f.segmentation.pixels.data();
    im.segmentation_stride = static_cast<int64_t>(f.segmentation.stride * sizeof(std::uint32_t));
    write_fitting(im, out);
    return SERVOSIM_OK;
  } catch (const render::RenderError& e) {
    try {
      note_render_failure(s->world(), e.what());
    } catch (...) {
    }
    return SERVOSIM_ERROR;
  } catch (...) {
    return SERVOSIM_ERROR;
  }
}

}  // namespace

InstanceServices::InstanceServices(const ServiceWorld& world, int frame, std::string frame_name)
    : world_(world), frame_(frame), frame_name_(std::move(frame_name)) {
  table_.struct_size = sizeof(servosim_host);
  table_.abi_version = SERVOSIM_ABI_VERSION;
  table_.context = this;
  table_.time = time_service;
  table_.log = log_service;
  table_.frame_pose = frame_pose_service;
  table_.target_geometry = target_geometry_service;
  table_.camera_model = camera_model_service;
  table_.cast_ray = cast_ray_service;
  table_.camera_image = camera_image_service;
}

}  // namespace servosim::host
