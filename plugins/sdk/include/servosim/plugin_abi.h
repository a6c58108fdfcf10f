/* servosim plugin ABI: the plain C contract between the host and a plugin
 * shared library. Nothing C++ crosses it: no exceptions, no STL, no Eigen.
 * Matrices cross as row-major doubles with their sizes.
 *
 * A plugin library exports exactly one symbol, SERVOSIM_ENTRY_POINT, of type
 * servosim_plugin_entry_fn. The host calls it with its own ABI version and
 * gets back a static, immutable plugin descriptor.
 *
 * ---------------------------------------------------------------------------
 * Versions and sizes (the rule every later change follows)
 *
 * SERVOSIM_ABI_VERSION changes only when an existing field changes meaning,
 * type or place; the host refuses a plugin of another version. Within a
 * version the ABI grows by revisions, and a revision only ever APPENDS fields
 * at the end of a struct (never in the middle, never removes one). Every
 * struct that crosses the ABI starts with `uint32_t struct_size`, the size
 * its writer was compiled with, so that each side knows which fields the
 * other one has:
 *
 *  - Structs a plugin gives the host (servosim_plugin, servosim_sensor_api,
 *    servosim_controller_api, servosim_param_spec, servosim_feature_info):
 *    the host accepts a struct_size from its own size down to the size of
 *    revision 2.0 (SERVOSIM_*_SIZE_2_0 below), reads only the fields that
 *    size holds and treats the missing ones as zero / NULL (so every field a
 *    revision adds has "absent" as its zero value). It refuses a struct_size
 *    larger than its own (the plugin was built against a newer header: update
 *    servosim) or smaller than the 2.0 size.
 *  - Structs the host gives a plugin (servosim_host, servosim_create_info,
 *    servosim_measure_request, servosim_sensor_output,
 *    servosim_controller_input, servosim_controller_output): their
 *    struct_size is the host's. A plugin reads or writes a field only when
 *    SERVOSIM_HAS_FIELD says the host's struct holds it; a host service that
 *    the host's table lacks is absent (the C++ SDK does both checks).
 *  - Structs a plugin passes to a host service for the host to fill
 *    (servosim_geometry, servosim_camera_model, servosim_ray_hit): the plugin
 *    sets struct_size to its own size; the host writes only what fits.
 *  - Arrays of structs are walked with the struct_size of their elements
 *    (SERVOSIM_ELEMENT), never with the reader's sizeof.
 *
 * Revisions of version 2:
 *   2.0  Every struct carries its size; creation takes servosim_create_info
 *        (with a per-instance seed and the instance's own frame; each
 *        parameter says whether the scene gave it or the host filled in its
 *        default); the sensor and controller tables are
 *        pointed to, each with its own size; feature_info() replaces
 *        feature_name() / feature_period() and declares what a row is (an
 *        image point's x or y, in normalized or pixel units); measure() takes
 *        a request that says whether it measures s or s* (s* learned at the
 *        desired pose); the sensor output says whether it holds the exact
 *        L_true; the controller output carries the control matrix D (named C
 *        in version 1) and the rank and condition number of the matrix its
 *        law is built on; cast_ray() takes and fills structs; parameters may
 *        be integer lists or choices, with numeric ranges and list lengths
 *        that the host checks before create().
 *   2.1  (2026-12) Appended: servosim_controller_input.gain, the scene's gain
 *        law (servosim_gain: constant, adaptive on |s - s*|, or adaptive on
 *        the law's pre-gain velocity as ViSP's vpServo evaluates it), and
 *        servosim_controller_output.lambda, the gain the law applied (NaN:
 *        the input's lambda). A 2.0 plugin runs unchanged (it never reads the
 *        one, the host finds NaN in the other); a 2.1 plugin in a 2.0 host
 *        sees no `gain` field and uses `lambda`.
 *   2.2  (2026-12) Appended to servosim_controller_input: the plant and the
 *        task in its joint space (docs/design.md, "The plant"): `plant`
 *        (free-flying camera or robot arm), `n` its degrees of freedom, the
 *        task Jacobian `J_s` (k x n, s_dot = J_s q_dot) and its desired-pose
 *        counterpart `J_s_star`, the Jacobian `J` of the control frame, the
 *        joint positions `q`, the previous command `q_dot_applied`, the limits
 *        `q_min`, `q_max`, and `J2` for the secondary features. Appended to
 *        servosim_controller_output: `q_dot` and `has_q_dot`, a command in
 *        joint velocities. A controller that leaves has_q_dot = 0 (every 2.0
 *        and 2.1 controller) commands the twist `v` as before, which the host
 *        resolves into joint velocities with a damped pseudo-inverse of J; a
 *        2.2 controller in a 2.1 host finds no `n` and commands a twist.
 *   2.3  (2026-12) Pixels (docs/design.md, "Rendering"). Appended to
 *        servosim_host: `camera_image`, a camera's rendered colour, depth and
 *        segmentation images (servosim_camera_image), rendered by the host
 *        when first asked for in an iteration. Appended to servosim_geometry:
 *        `segmentation_id`, the id the target's marks carry in segmentation
 *        images (its element i, a dot or a strip, carries segmentation_id + i;
 *        0 from a 2.2 host). Appended to servosim_camera_model: `distortion`,
 *        the Brown radial-tangential coefficients (k1, k2, p1, p2, k3) of the
 *        true camera or of the controller's model of it (all 0 from a 2.2
 *        host: no distortion). A 2.2 plugin runs unchanged; a 2.3 plugin in a
 *        2.2 host finds no camera_image service (the SDK says so) and zero
 *        distortion.
 *   2.4  (2026-12) Image lines. servosim_feature_kind gains
 *        SERVOSIM_FEATURE_LINE_RHO and SERVOSIM_FEATURE_LINE_THETA, the
 *        (rho, theta) rows of an image line x cos(theta) + y sin(theta) = rho
 *        [6.27] of the sensor's camera, and servosim_feature_info gains
 *        `line`, the line's index shared by its two rows, so that the host
 *        draws lines on frames and plots as it draws points. A plugin
 *        declares these kinds only when the host's struct holds `line`
 *        (SERVOSIM_HAS_FIELD; the SDK does so and declares GENERIC rows to a
 *        2.3 host, which refuses unknown kinds). A 2.3 plugin runs unchanged.
 *   (version 1, 2026-12: fixed-size structs, sizes had to match exactly.)
 * ---------------------------------------------------------------------------
 *
 * Ownership: every pointer the host passes is valid for the duration of the
 * call only, except `host` in servosim_create_info, valid until destroy();
 * pointers a host service writes into an out-struct (a geometry's xyz, body)
 * are valid until the plugin's call that used the service returns. Every
 * pointer a plugin returns (names, last_error) stays valid until the next call
 * on the same instance or its destroy().
 *
 * Frames and units: twists are (v, omega), SI units. A sensor's interaction
 * matrix multiplies the twist of the sensor's own frame relative to the object
 * it observes, expressed in the sensor frame (docs/notation.md); a controller
 * works in the control frame (the host moves every sensor's matrix there with
 * the twist transform [6.6]).
 */
#ifndef SERVOSIM_PLUGIN_ABI_H
#define SERVOSIM_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SERVOSIM_ABI_VERSION 2u
#define SERVOSIM_ABI_REVISION 4u /* the latest revision this header describes: 2.4 */
#define SERVOSIM_ENTRY_POINT "servosim_plugin_entry"

/* The size of `type` up to and including `field`. */
#define SERVOSIM_FIELD_END(type, field) (offsetof(type, field) + sizeof(((type*)0)->field))
/* True when the struct at `ptr` (of `type`, with its struct_size) holds `field`. */
#define SERVOSIM_HAS_FIELD(ptr, type, field) ((size_t)(ptr)->struct_size >= SERVOSIM_FIELD_END(type, field))
/* Element i of an array of structs whose elements are base->struct_size bytes apart. */
#define SERVOSIM_ELEMENT(type, base, i) \
  ((const type*)((const char*)(base) + (size_t)(i) * (size_t)((const type*)(base))->struct_size))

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
  SERVOSIM_BAD_PARAMETER = 2,    /* create(): a parameter is missing, mistyped or out of range;
                                    a host service: an invalid argument */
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
  SERVOSIM_PARAM_NUMBER_LIST = 5,  /* text "[1, 2.5, 3]" */
  SERVOSIM_PARAM_STRING_LIST = 6,  /* text "[a, b]" */
  SERVOSIM_PARAM_INTEGER_LIST = 7, /* text "[1, 2, 3]" (2.0) */
  SERVOSIM_PARAM_CHOICE = 8        /* one of the spec's `choices` (2.0) */
} servosim_param_type;

/* servosim_param_spec.flags: which bounds apply (numbers, integers and the
 * items of their lists). Zero: none. */
typedef enum servosim_param_flags {
  SERVOSIM_PARAM_HAS_MIN = 1,       /* value >= min_value */
  SERVOSIM_PARAM_HAS_MAX = 2,       /* value <= max_value */
  SERVOSIM_PARAM_MIN_EXCLUSIVE = 4, /* with HAS_MIN: value > min_value */
  SERVOSIM_PARAM_MAX_EXCLUSIVE = 8  /* with HAS_MAX: value < max_value */
} servosim_param_flags;

/* What a plugin accepts; the host rejects unknown keys, wrong types, values
 * outside the declared choices or bounds and lists of the wrong length
 * before create() (naming the scene's file, line and column), and lists
 * these in `servosim plugins`. */
typedef struct servosim_param_spec {
  uint32_t struct_size;      /* sizeof(servosim_param_spec) as the plugin was compiled */
  int32_t type;              /* servosim_param_type */
  const char* name;
  const char* default_value; /* text form; NULL when the parameter is required */
  const char* doc;
  const char* choices;       /* SERVOSIM_PARAM_CHOICE: the accepted values, '|'-separated ("a|b|c") */
  int32_t flags;             /* servosim_param_flags */
  int32_t min_items;         /* lists: at least this many items (0: any) */
  int32_t max_items;         /* lists: at most this many items (0: any) */
  double min_value;          /* bounds, as flags say */
  double max_value;
} servosim_param_spec;
#define SERVOSIM_PARAM_SPEC_SIZE_2_0 SERVOSIM_FIELD_END(servosim_param_spec, max_value)

/* A parameter in text form: as the scene gives it, or its declared default. */
typedef struct servosim_param {
  uint32_t struct_size; /* the host's sizeof(servosim_param): walk arrays with SERVOSIM_ELEMENT */
  const char* key;
  const char* value;
  int32_t given;        /* 1: the scene gave it; 0: the host filled in the declared default */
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
  uint32_t struct_size; /* set by the plugin before the call */
  int32_t kind;         /* servosim_geometry_kind */
  int32_t count;
  const double* xyz;    /* 3 doubles per point */
  double radius;        /* spheres */
  const char* body;     /* the frame the points are expressed in */
  uint32_t segmentation_id; /* 2.3: the id of the target's first mark (dot, strip, region, sphere) in
                               segmentation images; mark i has segmentation_id + i */
} servosim_geometry;

typedef struct servosim_camera_model {
  uint32_t struct_size;  /* set by the plugin before the call */
  int32_t width, height; /* pixels */
  double fx, fy, cx, cy; /* pixels */
  /* 2.3: Brown radial-tangential distortion (k1, k2, p1, p2, k3), OpenCV's order: the
   * normalized point x of X/Z is seen at x (1 + k1 r^2 + k2 r^4 + k3 r^6) +
   * (2 p1 x y + p2 (r^2 + 2 x^2), p1 (r^2 + 2 y^2) + 2 p2 x y), r^2 = x^2 + y^2,
   * then u = cx + fx x_d. All 0: a pinhole camera. */
  double distortion[5];
} servosim_camera_model;

/* 2.3: a camera's images, rendered from the world at the asked configuration
 * (the host renders a camera once per iteration and configuration, when it
 * is first asked). Row 0 is the top of the image; the pixel of column i and
 * row j is centred on (u, v) = (i, j). Every pointer is valid until the
 * plugin's call that used the service returns. */
typedef enum servosim_pixel_format {
  SERVOSIM_PIXEL_RGB8 = 1,      /* 3 x uint8 per pixel, R G B */
  SERVOSIM_PIXEL_DEPTH_F32 = 2, /* float: Z in metres in the camera frame, +infinity where nothing is seen */
  SERVOSIM_PIXEL_ID_U32 = 3     /* uint32: the segmentation id of what is seen (0: nothing) */
} servosim_pixel_format;

typedef struct servosim_camera_image {
  uint32_t struct_size; /* set by the plugin before the call */
  int32_t width, height;          /* pixels, those of the camera's true intrinsics */
  int32_t colour_format;          /* SERVOSIM_PIXEL_RGB8 */
  const uint8_t* colour;
  int64_t colour_stride;          /* bytes from one row to the next */
  int32_t depth_format;           /* SERVOSIM_PIXEL_DEPTH_F32 */
  const float* depth;
  int64_t depth_stride;           /* bytes */
  int32_t segmentation_format;    /* SERVOSIM_PIXEL_ID_U32 */
  const uint32_t* segmentation;
  int64_t segmentation_stride;    /* bytes */
} servosim_camera_image;

/* A ray in the world frame: from origin along direction (any finite non-zero
 * vector; the host normalizes it), up to max_distance (finite, > 0) metres. */
typedef struct servosim_ray {
  uint32_t struct_size; /* set by the plugin */
  double origin[3];
  double direction[3];
  double max_distance;
} servosim_ray;

typedef struct servosim_ray_hit {
  uint32_t struct_size; /* set by the plugin before the call */
  double distance;      /* along the unit direction, m */
  double normal[3];     /* unit surface normal at the hit, world frame, facing the ray */
} servosim_ray_hit;

typedef enum servosim_log_level {
  SERVOSIM_LOG_DEBUG = 0,
  SERVOSIM_LOG_INFO = 1,
  SERVOSIM_LOG_WARNING = 2,
  SERVOSIM_LOG_ERROR = 3
} servosim_log_level;

/* The services the host offers a plugin instance. Read-only: a plugin
 * observes the world, it never changes it. Every service is safe to call
 * with any argument: NULL pointers, unknown names, non-finite numbers give
 * SERVOSIM_BAD_PARAMETER (or nothing, for log), never a crash or an exception. */
typedef struct servosim_host {
  uint32_t struct_size; /* sizeof(servosim_host) as the host was compiled */
  uint32_t abi_version;
  void* context;        /* pass back to every service */

  double (*time)(void* context); /* simulated time, s (iteration x control period) */
  void (*log)(void* context, int32_t level, const char* message);

  /* Pose of a named frame (a body, a camera, "world") in the world, at the
   * current or the desired configuration, as a row-major 3x4 [R | t].
   * frame == NULL names this instance's own frame (a sensor's frame). */
  servosim_status (*frame_pose)(void* context, const char* frame, int32_t at, double out_wMf[12]);

  /* The geometry of a target named in the scene (exact: for ideal mode). */
  servosim_status (*target_geometry)(void* context, const char* target, servosim_geometry* out);

  /* A camera's intrinsics: truth != 0 gives the world's true camera,
   * truth == 0 the controller's model of it (which the scene may make wrong).
   * camera == NULL names this instance's own frame, which must be a camera. */
  servosim_status (*camera_model)(void* context, const char* camera, int32_t truth, servosim_camera_model* out);

  /* Ray cast against every body of the world: SERVOSIM_OK with the first hit,
   * SERVOSIM_FEATURE_LOST when nothing is hit within max_distance,
   * SERVOSIM_BAD_PARAMETER for NULL pointers, a zero or non-finite direction,
   * a non-finite origin or a max_distance that is not finite and > 0. */
  servosim_status (*cast_ray)(void* context, const servosim_ray* ray, servosim_ray_hit* out);

  /* 2.3: the images of a camera (camera == NULL: this instance's own frame,
   * which must be a camera) at the current or the desired configuration.
   * SERVOSIM_BAD_PARAMETER for an unknown camera or `at`; SERVOSIM_ERROR when
   * the host cannot render (no EGL: the log says why). */
  servosim_status (*camera_image)(void* context, const char* camera, int32_t at, servosim_camera_image* out);
} servosim_host;
#define SERVOSIM_HOST_SIZE_2_0 SERVOSIM_FIELD_END(servosim_host, cast_ray)

/* What create() is given. */
typedef struct servosim_create_info {
  uint32_t struct_size;
  const servosim_host* host;    /* valid until destroy() */
  const char* instance_name;    /* the scene's name of the sensor, or "controller" */
  const servosim_param* params; /* every declared parameter (defaults filled in), checked */
  int32_t param_count;
  uint64_t seed;                /* this instance's seed, derived from the scene's: seed all randomness with it */
  const char* frame;            /* the instance's own frame, which a NULL frame or camera names in the services
                                   (a sensor's frame; the controlled camera for the controller) */
} servosim_create_info;

/* --- sensors ------------------------------------------------------------- */

typedef enum servosim_feature_kind {
  SERVOSIM_FEATURE_GENERIC = 0, /* nothing more is declared */
  SERVOSIM_FEATURE_IMAGE_X = 1, /* the x coordinate of image point `point` of the sensor's camera */
  SERVOSIM_FEATURE_IMAGE_Y = 2, /* its y coordinate */
  SERVOSIM_FEATURE_LINE_RHO = 3,  /* 2.4: the rho of image line `line` of the sensor's camera,
                                     x cos(theta) + y sin(theta) = rho [6.27] (u, v for pixel units) */
  SERVOSIM_FEATURE_LINE_THETA = 4 /* 2.4: its theta (radians) */
} servosim_feature_kind;

typedef enum servosim_image_units {
  SERVOSIM_IMAGE_NORMALIZED = 0, /* x = X/Z [6.12] */
  SERVOSIM_IMAGE_PIXELS = 1      /* u = cx + fx x [6.17] */
} servosim_image_units;

/* What one row of s is. The host sets struct_size and zeroes the rest before
 * the call; the plugin fills what fits. */
typedef struct servosim_feature_info {
  uint32_t struct_size;
  const char* name;  /* short column name, [A-Za-z0-9_]+, e.g. "x0"; valid until the next call */
  double period;     /* 2*pi for an angle, pi for an orientation modulo pi, 0 for an ordinary value:
                        the host wraps s - s* into (-period/2, period/2] */
  int32_t kind;      /* servosim_feature_kind */
  int32_t point;     /* IMAGE_X / IMAGE_Y: the index of the point, shared by its x and y rows */
  int32_t units;     /* IMAGE_X / IMAGE_Y / LINE_RHO / LINE_THETA: servosim_image_units */
  int32_t line;      /* 2.4: LINE_RHO / LINE_THETA: the index of the line, shared by its rho and theta rows.
                        Declare the LINE_ kinds only when the host's struct holds this field. */
} servosim_feature_info;
#define SERVOSIM_FEATURE_INFO_SIZE_2_0 SERVOSIM_FIELD_END(servosim_feature_info, units)

typedef enum servosim_measure_purpose {
  SERVOSIM_FOR_S = 0,     /* the run's s */
  SERVOSIM_FOR_S_STAR = 1 /* s*: with at = DESIRED computed from the desired pose; with at = CURRENT
                             learned: the host has put the controlled frame at its desired pose */
} servosim_measure_purpose;

typedef struct servosim_measure_request {
  uint32_t struct_size;
  int32_t at;        /* servosim_pose_at: the configuration to measure in */
  int32_t purpose;   /* servosim_measure_purpose */
  int64_t iteration; /* -1 while the run is set up */
  double time;       /* s */
} servosim_measure_request;

/* Buffers allocated by the host, sized by dimension(). */
typedef struct servosim_sensor_output {
  uint32_t struct_size;
  int32_t k;
  double* s;          /* k values */
  double* L_hat;      /* k x 6, row-major: the model interaction matrix (depth as the scene chose) */
  double* L_true;     /* k x 6, row-major, or NULL when the host does not need it */
  uint8_t* valid;     /* k flags: 1 when the row was measured */
  int32_t has_L_true; /* the plugin sets 1 when it wrote the exact matrix into L_true (diagnostics only);
                         the host sets 0 before the call */
} servosim_sensor_output;

typedef struct servosim_sensor_api {
  uint32_t struct_size;
  int32_t (*dimension)(void* self); /* k, fixed once created; < 0 on failure */
  servosim_status (*feature_info)(void* self, int32_t row, servosim_feature_info* out);
  servosim_status (*measure)(void* self, const servosim_measure_request* request, servosim_sensor_output* out);
} servosim_sensor_api;
#define SERVOSIM_SENSOR_API_SIZE_2_0 SERVOSIM_FIELD_END(servosim_sensor_api, measure)

/* --- controllers --------------------------------------------------------- */

typedef enum servosim_gain_kind {
  SERVOSIM_GAIN_CONSTANT = 0,          /* lambda = constant */
  SERVOSIM_GAIN_ADAPTIVE_ERROR = 1,    /* lambda(|s - s*|): the input's lambda is that value */
  SERVOSIM_GAIN_ADAPTIVE_VELOCITY = 2  /* lambda(x), x the infinity norm of the law's pre-gain velocity
                                          D (s - s*), as ViSP's vpServo does: a controller that can evaluates it
                                          itself (the input's lambda is then lambda(|s - s*|), a fallback) */
} servosim_gain_kind;

/* The scene's gain law: lambda(x) = (at_zero - at_infinity) exp(-slope_at_zero x / (at_zero - at_infinity))
 * + at_infinity for the adaptive kinds (lambda(0) = at_zero, lambda(inf) = at_infinity, |lambda'(0)| =
 * slope_at_zero), `constant` otherwise. */
typedef struct servosim_gain {
  uint32_t struct_size;
  int32_t kind; /* servosim_gain_kind */
  double constant;
  double at_zero, at_infinity, slope_at_zero;
} servosim_gain;

typedef struct servosim_controller_input {
  uint32_t struct_size;
  int32_t k;            /* stacked primary features */
  const double* s;      /* k */
  const double* s_star; /* k */
  const double* e;      /* k: s - s* (angles wrapped by the sensors' periods) */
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
  const servosim_gain* gain; /* the scene's gain law (see `lambda`) (2.1) */
  /* 2.2: the plant and the task in its joint space. For the free-flying camera
   * (plant = SERVOSIM_PLANT_FREE_CAMERA) n = 6, the "joint velocities" are the
   * camera's twist, J = I6, J_s = L_hat, J_s_star = L_star and q, q_min,
   * q_max are NULL. */
  int32_t plant;            /* servosim_plant_kind */
  int32_t n;                /* degrees of freedom: the arm's actuated joints (6 for the free camera) */
  const double* J_s;        /* k x n: the task Jacobian, s_dot = J_s q_dot: each sensor's L_hat times the
                               motion of its frame relative to what it observes, eye-in-hand [6.5] or
                               eye-to-hand [6.9]-[6.11] */
  const double* J_s_star;   /* k x n: L* through the same kinematics (the robot at its current q) */
  const double* J;          /* 6 x n: the control frame's twist, expressed in it, per unit q_dot (cJc) */
  const double* q;          /* n: joint positions, rad or m (NULL for the free camera) */
  const double* q_dot_applied; /* n: the command applied over the previous period (zero at first) */
  const double* q_min;      /* n: lower joint limits (-inf for a continuous joint; NULL for the free camera) */
  const double* q_max;      /* n: upper joint limits (+inf for a continuous joint) */
  const double* J2;         /* k2 x n: the secondary features' Jacobian */
} servosim_controller_input;

typedef enum servosim_plant_kind {
  SERVOSIM_PLANT_FREE_CAMERA = 0, /* the free-flying camera of the chapter's simulations: q_dot = v */
  SERVOSIM_PLANT_ARM = 1          /* a robot arm's joints */
} servosim_plant_kind;

typedef struct servosim_controller_output {
  uint32_t struct_size;
  double v[6];      /* commanded twist of the control frame */
  /* 6 x k, row-major, host-allocated: the control matrix D of the law as
   * applied, v = -lambda D (s - s*) (+ any feed-forward term): L-hat+ for
   * C = L-hat+, L-hat*+ for C = L-hat*+, L-hat^-1 for C = I, L-hat^T for the
   * transpose law. The host logs the stability product D L_s (k >= 6) or
   * L_s D (k < 6) from it [6.66], [6.79], [6.81]. */
  double* D;
  int32_t has_D;    /* set to 1 when D was written; the host sets 0 before the call */
  /* The rank and 2-norm condition number of the matrix the law is built on
   * (L-hat, L-hat*, their mean...), for the log. The host sets rank = -1 and
   * cond = NaN before the call: left so, it logs those of the stacked L-hat. */
  int32_t rank;
  double cond;
  /* The gain the law applied, when the controller evaluated the gain law itself
   * (SERVOSIM_GAIN_ADAPTIVE_VELOCITY); the host sets NaN before the call and
   * logs the input's lambda when it is left so. */
  double lambda;
  /* 2.2: a command in joint space. A controller that writes q_dot (n values,
   * host-allocated) sets has_q_dot = 1: the host applies it and logs v = J q_dot
   * (then `v` is not read; D, when given, is the twist's: J D_q). Left at 0,
   * the host resolves `v` with a damped pseudo-inverse of J. */
  double* q_dot;
  int32_t has_q_dot;
} servosim_controller_output;

typedef struct servosim_controller_api {
  uint32_t struct_size;
  /* SERVOSIM_SINGULAR when the matrix the law is built on is singular by the
   * plugin's documented threshold: the host then stops the run (singular_task). */
  servosim_status (*compute)(void* self, const servosim_controller_input* in, servosim_controller_output* out);
} servosim_controller_api;
#define SERVOSIM_CONTROLLER_API_SIZE_2_0 SERVOSIM_FIELD_END(servosim_controller_api, compute)

/* --- the descriptor ------------------------------------------------------ */

typedef struct servosim_plugin {
  uint32_t struct_size; /* sizeof(servosim_plugin) as the plugin was compiled */
  uint32_t abi_version; /* SERVOSIM_ABI_VERSION as the plugin was compiled */
  int32_t kind;         /* servosim_kind */
  const char* name;     /* unique among loaded plugins, [a-z0-9_]+ */
  const char* version;
  const char* description;
  const servosim_param_spec* params; /* param_count specs, each params[0].struct_size bytes apart */
  int32_t param_count;

  /* Creates an instance. On failure returns non-OK and writes a message into
   * error (error_size bytes, NUL-terminated). */
  servosim_status (*create)(const servosim_create_info* info, void** out_self, char* error, size_t error_size);
  void (*destroy)(void* self);
  /* The message of the instance's last failed call (a non-OK status, a
   * negative dimension); "" or NULL when there is none. */
  const char* (*last_error)(void* self);

  const servosim_sensor_api* sensor;         /* kind == SERVOSIM_KIND_SENSOR, else NULL */
  const servosim_controller_api* controller; /* kind == SERVOSIM_KIND_CONTROLLER, else NULL */
} servosim_plugin;
#define SERVOSIM_PLUGIN_SIZE_2_0 SERVOSIM_FIELD_END(servosim_plugin, controller)

typedef const servosim_plugin* (*servosim_plugin_entry_fn)(uint32_t host_abi_version);

#ifdef __cplusplus
}
#endif

#endif /* SERVOSIM_PLUGIN_ABI_H */
