/* servosim plugin ABI: the plain C contract between the host and a plugin
 * shared library. Nothing C++ crosses it: no exceptions, no STL, no Eigen.
 * Matrices cross as row-major doubles with their sizes.
 *
 * A plugin library exports exactly one symbol, SERVOSIM_ENTRY_POINT, of type
 * servosim_plugin_entry_fn. The host calls it with its own ABI version and
 * gets back a static, immutable plugin descriptor. The host refuses the
 * library if the descriptor's abi_version or struct_size differ from its own.
 *
 * Ownership: every pointer the host passes is valid for the duration of the
 * call only, except `host` given to create(), valid until destroy(); pointers
 * a host service writes into an out-struct (a geometry's xyz, body) are valid
 * until the plugin's call that used the service returns. Every pointer a
 * plugin returns (names, last_error) stays valid until the next call on the
 * same instance or its destroy().
 *
 * Layout rule for every future ABI version: struct_size and abi_version stay
 * the first two fields of servosim_plugin and servosim_host, so that either
 * side can read them before trusting the rest.
 *
 * Frames and units: twists are (v, omega), SI units; a sensor's interaction
 * matrix is written for the twist of the sensor frame expressed in that frame;
 * a controller works in the control frame (the host moves every sensor's
 * matrix there with the twist transform [6.6]).
 */
#ifndef SERVOSIM_PLUGIN_ABI_H
#define SERVOSIM_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SERVOSIM_ABI_VERSION 1u
#define SERVOSIM_ENTRY_POINT "servosim_plugin_entry"

/* Put in front of the entry point's definition; build plugins with
 * -fvisibility=hidden so that it is the library's only exported symbol. */
#ifndef SERVOSIM_PLUGIN_EXPORT
#if defined(_WIN32)
#define SERVOSIM_PLUGIN_EXPORT __declspec(dllexport)
#else
#define SERVOSIM_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif
#endif

typedef enum servosim_status {
  SERVOSIM_OK = 0,
  SERVOSIM_ERROR = 1,            /* any failure; the message is in last_error */
  SERVOSIM_BAD_PARAMETER = 2,    /* a parameter is missing, mistyped or out of range */
  SERVOSIM_FEATURE_LOST = 3,     /* a sensor cannot measure its features (e.g. out of view) */
  SERVOSIM_SINGULAR = 4          /* a controller's task is singular */
} servosim_status;

typedef enum servosim_kind { SERVOSIM_KIND_SENSOR = 1, SERVOSIM_KIND_CONTROLLER = 2 } servosim_kind;

/* --- parameters ---------------------------------------------------------- */

typedef enum servosim_param_type {
  SERVOSIM_PARAM_NUMBER = 1,
  SERVOSIM_PARAM_INTEGER = 2,
  SERVOSIM_PARAM_BOOL = 3,
  SERVOSIM_PARAM_STRING = 4,
  SERVOSIM_PARAM_NUMBER_LIST = 5, /* text "[1, 2.5, 3]" */
  SERVOSIM_PARAM_STRING_LIST = 6  /* text "[a, b]" */
} servosim_param_type;

/* What a plugin accepts; the host rejects unknown keys and wrong types
 * before create() and lists these in `servosim plugins`. */
typedef struct servosim_param_spec {
  const char* name;
  int32_t type;              /* servosim_param_type */
  const char* default_value; /* text form; NULL when the parameter is required */
  const char* doc;
} servosim_param_spec;

/* A parameter as given in the scene, in text form. */
typedef struct servosim_param {
  const char* key;
  const char* value;
} servosim_param;

/* --- host services ------------------------------------------------------- */

typedef enum servosim_pose_at {
  SERVOSIM_AT_CURRENT = 0, /* the world as it is now */
  SERVOSIM_AT_DESIRED = 1  /* the world with the controlled frame at its desired pose */
} servosim_pose_at;

typedef enum servosim_geometry_kind {
  SERVOSIM_GEOMETRY_POINTS = 1,   /* count points */
  SERVOSIM_GEOMETRY_SEGMENTS = 2, /* count segments: 2 * count points */
  SERVOSIM_GEOMETRY_POLYGON = 3,  /* count vertices of one planar polygon */
  SERVOSIM_GEOMETRY_SPHERE = 4    /* 1 centre point and a radius */
} servosim_geometry_kind;

/* A target's tagged geometry, in the frame of the body it is attached to. */
typedef struct servosim_geometry {
  int32_t kind;      /* servosim_geometry_kind */
  int32_t count;
  const double* xyz; /* 3 doubles per point */
  double radius;     /* spheres */
  const char* body;  /* the frame the points are expressed in */
} servosim_geometry;

typedef struct servosim_camera_model {
  double fx, fy, cx, cy; /* pixels */
  int32_t width, height; /* pixels */
} servosim_camera_model;

typedef enum servosim_log_level {
  SERVOSIM_LOG_DEBUG = 0,
  SERVOSIM_LOG_INFO = 1,
  SERVOSIM_LOG_WARNING = 2,
  SERVOSIM_LOG_ERROR = 3
} servosim_log_level;

/* The services the host offers a plugin instance. Read-only: a plugin
 * observes the world, it never changes it. */
typedef struct servosim_host {
  uint32_t struct_size; /* sizeof(servosim_host) as the host was compiled */
  uint32_t abi_version;
  void* context;        /* pass back to every service */

  double (*time)(void* context); /* simulated time, s */
  void (*log)(void* context, int32_t level, const char* message);

  /* Pose of a named frame (a body, a camera, a sensor, "world") in the world,
   * at the current or the desired configuration, as a row-major 3x4 [R | t].
   * frame == NULL names this instance's own frame (a sensor's `camera`). */
  servosim_status (*frame_pose)(void* context, const char* frame, int32_t at, double out_wMf[12]);

  /* The geometry of a target named in the scene (exact: for ideal mode). */
  servosim_status (*target_geometry)(void* context, const char* target, servosim_geometry* out);

  /* A camera's intrinsics: truth != 0 gives the world's true camera,
   * truth == 0 the controller's model of it (which the scene may make wrong).
   * camera == NULL names this instance's own camera (a sensor's `camera`). */
  servosim_status (*camera_model)(void* context, const char* camera, int32_t truth, servosim_camera_model* out);

  /* Ray cast in the world frame: distance to the first hit along `direction`
   * (unit) from `origin`, within max_distance. Returns SERVOSIM_FEATURE_LOST
   * when nothing is hit. out_normal (may be NULL) gets the surface normal. */
  servosim_status (*cast_ray)(void* context, const double origin[3], const double direction[3], double max_distance,
                              double* out_distance, double out_normal[3]);
} servosim_host;

/* --- sensors ------------------------------------------------------------- */

/* Buffers allocated by the host, sized by dimension(). */
typedef struct servosim_sensor_output {
  int32_t k;
  double* s;      /* k values */
  double* L_hat;  /* k x 6, row-major: the model interaction matrix (depth as the scene chose) */
  double* L_true; /* k x 6, row-major, or NULL: the exact matrix, for diagnostics only */
  uint8_t* valid; /* k flags: 1 when the row was measured */
} servosim_sensor_output;

typedef struct servosim_sensor_api {
  int32_t (*dimension)(void* self);                       /* k, fixed once created; < 0 on failure */
  const char* (*feature_name)(void* self, int32_t row);   /* short column name, e.g. "x0"; NULL on failure */
  /* Period of a row that is an angle (2*pi for theta, pi for an orientation
   * defined modulo pi), 0 for an ordinary value; the host wraps s - s* into
   * (-period/2, period/2]. May be NULL: no periodic rows. NaN on failure
   * (message in last_error). */
  double (*feature_period)(void* self, int32_t row);
  /* Measures s and L at `at`: SERVOSIM_AT_DESIRED gives s* and L at s*
   * computed from the desired pose. */
  servosim_status (*measure)(void* self, int32_t at, servosim_sensor_output* out);
} servosim_sensor_api;

/* --- controllers --------------------------------------------------------- */

typedef struct servosim_controller_input {
  int32_t k;            /* stacked primary features */
  const double* s;      /* k */
  const double* s_star; /* k */
  const double* e;      /* k: s - s* (angles wrapped by the sensors) */
  const double* L_hat;  /* k x 6: model matrix at s, in the control frame */
  const double* L_star; /* k x 6: model matrix at s*, in the control frame */
  const uint8_t* valid; /* k */
  int32_t k2;           /* secondary features (role: secondary), may be 0 */
  const double* s2;     /* k2 */
  const double* L2;     /* k2 x 6, control frame */
  double lambda;        /* gain for this iteration (constant or adaptive, from the scene) */
  double time;          /* s */
  double dt;            /* control period, s */
  int64_t iteration;
  const double* v_applied; /* 6: twist applied over the previous period (zero at first) */
} servosim_controller_input;

typedef struct servosim_controller_output {
  double v[6];    /* commanded twist of the control frame */
  /* 6 x k, row-major, host-allocated: the control matrix D of the law as
   * applied, v = -lambda D (s - s*) (+ any feed-forward term): L-hat+ for
   * C = L-hat+, L-hat*+ for C = L-hat*+, L-hat^-1 for C = I, L-hat^T for the
   * transpose law. The host logs the stability product D L_s (k >= 6) or
   * L_s D (k < 6) from it [6.66], [6.79], [6.81]. */
  double* C;
  int32_t has_C;  /* set to 1 when C was written (for the stability diagnostics) */
} servosim_controller_output;

typedef struct servosim_controller_api {
  servosim_status (*compute)(void* self, const servosim_controller_input* in, servosim_controller_output* out);
} servosim_controller_api;

/* --- the descriptor ------------------------------------------------------ */

typedef struct servosim_plugin {
  uint32_t struct_size; /* sizeof(servosim_plugin) as the plugin was compiled */
  uint32_t abi_version; /* SERVOSIM_ABI_VERSION as the plugin was compiled */
  int32_t kind;         /* servosim_kind */
  const char* name;     /* unique among loaded plugins, [a-z0-9_]+ */
  const char* version;
  const char* description;
  const servosim_param_spec* params;
  int32_t param_count;

  /* Creates an instance. On failure returns non-OK and writes a message into
   * error (error_size bytes, NUL-terminated). */
  servosim_status (*create)(const servosim_host* host, const char* instance_name, const servosim_param* params,
                            int32_t param_count, void** out_self, char* error, size_t error_size);
  void (*destroy)(void* self);
  /* The message of the instance's last failed call (a non-OK status, a
   * negative dimension, a NULL name); "" or NULL when there is none. */
  const char* (*last_error)(void* self);

  servosim_sensor_api sensor;         /* kind == SERVOSIM_KIND_SENSOR */
  servosim_controller_api controller; /* kind == SERVOSIM_KIND_CONTROLLER */
} servosim_plugin;

typedef const servosim_plugin* (*servosim_plugin_entry_fn)(uint32_t host_abi_version);

#ifdef __cplusplus
}
#endif

#endif /* SERVOSIM_PLUGIN_ABI_H */
