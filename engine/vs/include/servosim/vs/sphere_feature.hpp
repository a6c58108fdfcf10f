// A sphere seen by the camera: its image ellipse and the feature
// s = (a, xg, yg) (chapter [6.34] applied to a sphere, section 6.3.3.1
// [6.88]-[6.89]).
//
// A sphere of radius R and centre X0 = (X0, Y0, Z0) (camera frame), entirely
// in front of the camera (Z0 > R, hence |X0| > R), is seen through its tangent
// cone p^T (X0 X0^T - K I) p = 0, p = (x, y, 1), K = |X0|^2 - R^2: an ellipse.
// With s2 = Z0^2 - R^2 its exact moments are
//
//   xg = X0 Z0 / s2,  yg = Y0 Z0 / s2,  a = pi R^2 sqrt(K) / s2^(3/2),
//   (n20 n11; n11 n02) = R^2 / (4 s2) (I2 + q q^T / s2),  q = (X0, Y0).
//
// The limb (contact circle) lies on the plane X0 . X = K, so
// 1/Z = (X0 x + Y0 y + Z0) / K: (A, B, C) = X0 / K, and 1/Zg = Z0 / s2.
#pragma once

#include "servosim/math/types.hpp"
#include "servosim/vs/feature.hpp"

namespace servosim {

// The image ellipse of a sphere: area, centre of gravity, normalized centred
// second-order moments n_ij = mu_ij / a [6.35], and the limb plane.
struct SphereImage {
  double a = 0.0;
  double xg = 0.0;
  double yg = 0.0;
  double n20 = 0.0;
  double n11 = 0.0;
  double n02 = 0.0;
  InverseDepthPlane limb;  // 1/Z = A x + B y + C on the contact circle, (A, B, C) = X0 / K
};

// The exact image ellipse of the sphere (cX0, R), closed form above.
// Throws std::invalid_argument unless R > 0, all values are finite, the camera
// is outside the sphere (|cX0| > R) and the sphere is entirely in front of the
// camera (Z0 > R).
SphereImage sphere_image(const Vector3& cX0, double R);

// Interaction matrix of s = (a, xg, yg) of the sphere's image: [6.34] with the
// ellipse's moments and the limb plane (A, B, C) = X0 / K, valid for any
// sphere position (area_centroid_interaction):
//
//   L_a  = [ -aA  -aB  a(3/Zg - C)  3a yg  -3a xg  0 ]
//   L_xg = [ -1/Zg  0  xg/Zg + e1  xg yg + 4n11  -(1 + xg^2 + 4n20)  yg ]
//   L_yg = [ 0  -1/Zg  yg/Zg + e2  1 + yg^2 + 4n02  -xg yg - 4n11  -xg ]
//
// e1 = 4(A n20 + B n11), e2 = 4(A n11 + B n02). For a centred sphere,
// X0 = (0, 0, Z0), it is [6.88] with 1/Zg = Z0/(Z0^2 - R^2), r^2 = R^2/(Z0^2 - R^2):
//
//   L_s = [   0      0    2a/Zg     0         0      0 ]
//         [ -1/Zg    0      0       0    -(1 + r^2)  0 ]
//         [   0    -1/Zg    0    1 + r^2      0      0 ]
//
// Its kernel is the rotations about the sphere's centre: expressed there
// (change_frame(L_s, cMs), cMs = (I, X0), i.e. L_s [I [X0]x; 0 I]) it is the
// span of the three rotations [6.89].
InteractionMatrix<3> sphere_interaction(const SphereImage& image);

// s = (a, xg, yg) of the sphere (cX0, R) and its interaction matrix.
// Throws as sphere_image.
Feature<3> sphere_feature(const Vector3& cX0, double R);

}  // namespace servosim
