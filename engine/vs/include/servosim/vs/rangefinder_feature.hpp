// Proximity rangefinders (chapter section 6.4, [6.103]-[6.106]).
//
// A narrow-field sensor S measures the distance Z from its origin, along its
// axis z_s, to a plane of the scene. The plane is given in the sensor frame by
// a unit normal sn and an offset sd with the convention
//
//   sn . X = sd   for every point X of the plane   (as InverseDepthPlane::from_plane),
//
// so the beam point Z z_s lies on it for Z = sd / (sn . z_s) = sd / sn_z.
// (Flipping both sn and sd describes the same plane and gives the same Z.)
// Twists are those of the sensor frame, (v, omega), expressed in it.
#pragma once

#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// Which interaction matrix to use for a measured distance.
enum class RangefinderModel {
  // The exact L_Z for a plane of any orientation (see rangefinder_interaction).
  kExact,
  // [6.103]: L_Z = (0 0 -1 0 0 0), exact only when the plane is perpendicular
  // to the beam; elsewhere an approximation a user may choose (no normal needed).
  kPerpendicularPlane,
};

// Interaction matrix of the distance Z > 0 measured along z_s to the plane of
// unit normal sn (sensor frame), sn_z != 0:
//
//   L_Z = -1/sn_z [ sn^T   (P x sn)^T ],   P = (0, 0, Z) the beam's hit point,
//       = [ -nx/nz  -ny/nz  -1   Z ny/nz  -Z nx/nz  0 ]
//
// (from Z = sd/sn_z with sd_dot = -sn . v and sn_dot = sn x omega). For a
// perpendicular plane, sn = (0, 0, +-1), it is [6.103]. With
// RangefinderModel::kPerpendicularPlane it returns [6.103] whatever sn.
// Allocation-free. Throws unless sn is a finite unit vector, Z is finite and
// > 0 and |sn_z| > 1e-9 (the beam is not parallel to the plane).
RowVector6 rangefinder_interaction(const Vector3& sn, double Z,
                                   RangefinderModel model = RangefinderModel::kExact);

// The distance s = Z = sd / sn_z from the sensor to the plane sn . X = sd
// (sensor frame) along z_s, and its L_Z (see rangefinder_interaction).
// Throws unless sn is a finite unit vector, sd is finite, the beam is not
// parallel to the plane (|sn_z| > 1e-9) and the plane lies ahead of the
// sensor (Z > 0; Z <= 0 means the plane is behind it or passes through it).
Feature<1> rangefinder_feature(const Vector3& sn, double sd, RangefinderModel model = RangefinderModel::kExact);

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

// n rangefinders rigidly mounted on a control frame R_O, sensor i at pose
// oMs[i] (beam along its z axis), all looking at the plane on . X = od given in
// R_O (on unit). Returns s = (Z_1, ..., Z_n) and the n x 6 matrix whose row i
// is L_Zi (in the sensor frame, per `model`) moved to R_O:
// L_i = change_frame(L_Zi, s_iMo) [6.6], [6.104]. With kPerpendicularPlane and
// sensors whose axes are parallel to z_O, row i is [6.105].
// Allocates (n is dynamic). Throws, naming the sensor index, when a sensor's
// beam is parallel to the plane or the plane is behind it, or on bad input.
FeatureX rangefinder_array_feature(const std::vector<Pose>& oMs, const Vector3& on, double od,
                                   RangefinderModel model = RangefinderModel::kExact);

}  // namespace servosim
