// What a scene file may hold (docs/scene-format.md, "Limits"): the one owner
// of every bound the loader checks. A value beyond one is
// something a user cannot mean (a typo, a unit mix-up, a corrupted file); it
// is refused at its line rather than run.
#pragma once

#include <cstddef>
#include <cstdint>

namespace servosim::scene::limits {

// ---- files ----------------------------------------------------------------
// Checked with stat() before a file is opened: a larger file is refused
// without being read.
constexpr std::uintmax_t kMaxSceneFileBytes = 16u << 20;  // a scene file or an include
constexpr std::uintmax_t kMaxSceneBytes = 64u << 20;      // a scene and all its includes together
constexpr std::uintmax_t kMaxMeshFileBytes = 256u << 20;  // a mesh file named by a shape or a robot's link
constexpr std::uintmax_t kMaxUrdfFileBytes = 16u << 20;   // a robot description (URDF)
constexpr std::uintmax_t kMaxTextureFileBytes = 256u << 20;  // a body's texture image (PNG, JPEG)
constexpr int kMaxIncludeDepth = 16;                      // files in one include chain, the top one first
constexpr int kMaxIncludedFiles = 256;                    // include entries loaded, repeats counted
constexpr std::uintmax_t kMaxPathBytes = 4096;            // a path as written or resolved (PATH_MAX)

// ---- YAML -------------------------------------------------------------------
constexpr int kMaxNesting = 64;         // levels of lists and maps
constexpr long kMaxYamlNodes = 250'000;  // nodes of a scene and its includes, aliases expanded
constexpr int kMaxNameLength = 128;     // a name of a body, target, camera, frame, sensor or plugin; the scene's name
constexpr std::size_t kMaxScalarBytes = 4096;  // a key or a value (a path at most, kMaxPathBytes)

// ---- numbers ----------------------------------------------------------------
// Every number lies in the doubles' normal range: a value that overflows
// (1e400) or underflows (1e-400, or a subnormal like 1e-310) is refused as
// out of range, never read as inf or 0.
constexpr double kMaxLength = 1e6;          // m: coordinates, translations, sizes, radii, offsets
constexpr double kMaxAngleDeg = 1e4;        // deg: each angle of a pose (rpy, theta*u components)
constexpr double kMaxAngleRad = kMaxAngleDeg * 3.14159265358979323846 / 180.0;  // the same in rad, ~174.5
constexpr double kMaxLinearSpeed = 1e3;     // m/s: a body's scripted linear velocity, per component
constexpr double kMaxAngularSpeed = 1e3;    // rad/s: its angular velocity, per component
constexpr double kMaxFocalPixels = 1e7;     // px: fx, fy
constexpr double kMaxPrincipalPixels = 1e7;  // px: |cx|, |cy|
constexpr double kMaxMeshScale = 1e6;
constexpr double kMaxDistortion = 1e6;      // |k1|, |k2|, |p1|, |p2|, |k3| of a lens distortion

// ---- timing and stop ----------------------------------------------------------
constexpr double kMinPeriod = 1e-6;         // s: the smallest control_period and physics_step
constexpr double kMaxControlPeriod = 1e3;   // s
constexpr long kMaxIterations = 10'000'000;  // stop.max_iterations
constexpr double kMaxTime = 1e9;            // s: stop.max_time (also its default)

// ---- gain -------------------------------------------------------------------
// With C L = I the discrete loop is e(k+1) = (1 - lambda dt) e(k): it diverges
// for lambda dt > 2 and oscillates forever at 2. The largest gain (a constant,
// or an adaptive gain's l0 = lambda(0)) times control_period must be below it.
constexpr double kMaxGainTimesPeriod = 2.0;

}  // namespace servosim::scene::limits
