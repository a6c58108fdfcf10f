// Proximity rangefinders (chapter section 6.4, [6.103]-[6.106]).
//
// A narrow-field sensor S measures the distance Z from its origin, along its
// axis z_s, to a plane of the scene. The plane is given in the sensor frame
// with the project's plane convention (servosim/math/plane.hpp):
//
//   sn . X = sd   for every point X of the plane,
//
// so the beam point Z z_s lies on it for Z = sd / (sn . z_s) = sd / sn_z.
// (Flipping both sn and sd describes the same plane and gives the same Z.)
// Every L here multiplies the twist (v, omega) of the sensor frame (or of the
// control frame R_O that carries the sensors) relative to the plane,
// expressed in that frame (docs/notation.md).
//
// A beam has an echo, or has none: a beam too close to parallel to the plane
// (incidence > kRangefinderMaxIncidence) or a plane behind the sensor gives a
// reading without echo, a normal outcome of the measurement that a sensor
// plugin reports as SERVOSIM_FEATURE_LOST (or as an invalid row). Only bad
// input (a non-unit normal, a non-finite value) throws std::invalid_argument.
#pragma once

#include <string>
#include <vector>

#include "servosim/math/plane.hpp"
#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// The largest incidence angle (between the beam and the plane's normal) that
// still returns an echo: 80 degrees, in radians. Past it a real rangefinder
// (ultrasonic, infrared, time of flight) loses the echo: the energy sent back
// falls with the cosine of the incidence (a glossy surface sends it away), and
// the spot smears over 1/cos of its width, so what comes back is no longer
// the distance along the axis. It also bounds the model: Z and the entries of
// L_Z grow as 1/cos and tan of the incidence, at most 5.8 and 5.7 times those
// of a perpendicular plane at 80 degrees.
inline constexpr double kRangefinderMaxIncidence = 80.0 * 3.14159265358979323846 / 180.0;

// Whether a beam gives a distance, and why not.
enum class RangefinderEcho {
  kEcho,     // Z and L_Z are valid
  kGrazing,  // no echo: incidence > kRangefinderMaxIncidence (the beam nearly parallel to the plane)
  kBehind,   // no echo: the plane is behind the sensor or passes through its origin (Z <= 0)
};

// A short phrase for messages: "echo", "no echo: grazing incidence (more than
// 80 deg from the plane's normal)", "no echo: the plane is behind the sensor".
std::string describe(RangefinderEcho echo);

// One beam's reading.
struct RangefinderReading {
  RangefinderEcho echo = RangefinderEcho::kBehind;
  // Angle between the beam and the plane's normal line, rad, in [0, pi/2].
  double incidence = 0.0;
  // s = Z and L_Z with an echo; zero without.
  Feature<1> feature{Eigen::Matrix<double, 1, 1>::Zero(), RowVector6::Zero()};

  bool has_echo() const { return echo == RangefinderEcho::kEcho; }
};

// Which interaction matrix to use for a measured distance.
enum class RangefinderModel {
  // The exact L_Z for a plane of any orientation (see rangefinder_interaction).
  kExact,
  // [6.103]: L_Z = (0 0 -1 0 0 0), exact only when the plane is perpendicular
  // to the beam; elsewhere an approximation a user may choose (no normal needed).
  kPerpendicularPlane,
};

// Interaction matrix of the distance Z > 0 measured along z_s to the plane of
// unit normal sn (sensor frame), for the sensor's own twist:
//
//   L_Z = -1/sn_z [ sn^T   (P x sn)^T ],   P = (0, 0, Z) the beam's hit point,
//       = [ -nx/nz  -ny/nz  -1   Z ny/nz  -Z nx/nz  0 ]
//
// (from Z = sd/sn_z with sd_dot = -sn . v and sn_dot = sn x omega). For a
// perpendicular plane, sn = (0, 0, +-1), it is [6.103]. With
// RangefinderModel::kPerpendicularPlane it returns [6.103] whatever sn.
// Allocation-free. A measured Z exists only with an echo: throws unless sn is
// a finite unit vector, Z is finite and > 0 and the incidence is within
// kRangefinderMaxIncidence (use rangefinder_hit to classify a hit first).
RowVector6 rangefinder_interaction(const Vector3& sn, double Z,
                                   RangefinderModel model = RangefinderModel::kExact);

// The reading of a beam that hit a surface at distance Z along z_s, with the
// surface's unit normal sn at the hit (sensor frame), e.g. from a ray cast:
// kGrazing past the incidence limit, else s = Z and L_Z (rangefinder_interaction).
// Throws unless sn is a finite unit vector and Z is finite and > 0 (a hit lies ahead).
RangefinderReading rangefinder_hit(const Vector3& sn, double Z, RangefinderModel model = RangefinderModel::kExact);

// The reading of the beam along z_s on the plane sn . X = sd (sensor frame):
// s = Z = sd / sn_z and its L_Z (see rangefinder_interaction), or no echo:
// kGrazing past the incidence limit (whichever side the plane is on), else
// kBehind when Z <= 0. Throws unless the plane's normal is a finite unit
// vector and its offset is finite.
RangefinderReading rangefinder_feature(const Plane& s_plane, RangefinderModel model = RangefinderModel::kExact);

// [6.104]-[6.105]: the [6.103] row of a sensor S_i at oX_i = (X_i, Y_i, Z_i) in
// a control frame R_O, its axis parallel to z_O, rewritten for twists of R_O:
//
//   L_Zi = (0 0 -1 0 0 0) [ I3  -[oX_i]x ] = ( 0  0  -1  -Y_i  X_i  0 )    [6.105]
//                         [ 0      I3    ]
//
// The matrix on the right is twist_transform(sMo), sMo = (I, -oX_i) [6.6],
// i.e. change_frame(L_Z, sMo). Z_i does not enter (the text has Z_i = 0).
// Allocation-free. Throws unless oX_i is finite.
RowVector6 rangefinder_interaction_parallel(const Vector3& oX_i);

// The readings of n rangefinders rigidly mounted on a control frame R_O.
struct RangefinderArrayReading {
  // Sensor i's reading in its own frame (L_Zi for its own twist).
  std::vector<RangefinderReading> sensors;
  // s = (Z_1, ..., Z_n) and the n x 6 matrix whose row i is L_Zi moved to R_O
  // [6.104]; the rows of sensors without echo are zero.
  FeatureX feature;

  bool all_echo() const;
  // Index of the first sensor without echo, -1 when every sensor has one.
  int first_without_echo() const;
};

// n rangefinders on R_O, sensor i at pose oMs[i] (beam along its z axis), all
// looking at the plane on . X = od given in R_O. Row i of the stacked L is
// L_Zi (in the sensor frame, per `model`) moved to R_O:
// L_i = change_frame(L_Zi, s_iMo) [6.6], [6.104], for the twist of R_O. With
// kPerpendicularPlane and sensors whose axes are parallel to z_O, row i is
// [6.105]. A sensor whose beam grazes the plane or has it behind has no echo
// (its reading says which). Allocates (n is dynamic). Throws on bad input
// (no sensor, a bad plane, a non-finite pose, naming the sensor index).
RangefinderArrayReading rangefinder_array_feature(const std::vector<Pose>& oMs, const Plane& o_plane,
                                                  RangefinderModel model = RangefinderModel::kExact);

}  // namespace servosim
