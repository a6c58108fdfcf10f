// The virtual link of a task [6.87]: S* = Ker L_s, the motions that leave s
// unchanged, its class N = dim S*, and its name in the chapter's Fig. 6.20
// from N, T = dim(S* ∩ {omega = 0}) (free translations) and R = N - T
// (free rotations), with each link's shape checked.
//
// Twists are (v, omega) of one frame, expressed at one point P of it: the
// kernel of L_P = L_c cVp [6.6] (as [6.88]-[6.89] move L to the sphere's
// centre). A pure rotation about an axis through Q, seen at P, is
// (omega x (P - Q), omega); P's choice changes the basis, not the link.
//
// Tolerances (docs/analyze.md): the rank of L is the project's one answer,
// task_rank_and_condition()'s (singular values of the row-scaled L at most
// kDefaultRankTolerance sigma_max are zero); the kernel is taken from that
// same row-scaled matrix. The split and the shape tests work on an
// orthonormal basis of the kernel (entries at most 1), with kLinkTolerance.
#pragma once

#include <string>

#include "servosim/math/linalg.hpp"
#include "servosim/math/types.hpp"

namespace servosim {

// Fig. 6.20's links, and None for a kernel that is none of them.
enum class LinkName { Rigid, Prismatic, Rotoid, SlidingPivot, PlanarRest, PivotBall, Rectilinear, AnnulateLinear,
                      Punctual, None };

// "rigid", "prismatic", ..., "none of these".
const char* link_name(LinkName name);

// A singular value of the orthonormal kernel basis' omega (or v) block, and
// every shape residual, at most this counts as zero (a residual that grows
// with the distance of the rotation centre is compared with
// kLinkTolerance (1 + |centre|)).
inline constexpr double kLinkTolerance = 1e-6;

struct VirtualLink {
  int N = 0, T = 0, R = 0;
  MatrixX kernel;        // 6 x N, orthonormal basis of S*
  MatrixX translations;  // 6 x T, orthonormal: S* ∩ {omega = 0}
  MatrixX rotations;     // 6 x n: S* ∩ {v = 0}, pure rotations about axes through P
  // The rotations' common point Q - P (modulo the free translations: the
  // one nearest P), when R > 0 and one exists within the tolerance.
  bool has_centre = false;
  Vector3 centre = Vector3::Zero();
  double centre_residual = 0.0;  // |v - omega x (P - Q)| left outside the translations, least squares
  LinkName name = LinkName::None;
  std::string reason;  // why None; "" otherwise
};

// Classifies span(K) (K: 6 x N, any basis of a kernel at P; N = 0: rigid).
VirtualLink classify_kernel(const MatrixX& K);

// The kernel of L (k x 6, twists at P) by the project's rank test, classified.
VirtualLink virtual_link(const MatrixX& L, double rel_tol = kDefaultRankTolerance);

// A basis of span(K) in the chapter's form ([6.89], [6.106]): the columns are
// the rows of the reduced row-echelon form of K^T (each with a leading 1),
// entries below 1e-12 in magnitude written as 0. Same span as K.
MatrixX echelon_basis(const MatrixX& K);

}  // namespace servosim
