// The hybrid task: a visual task e1 that controls m < 6 degrees of freedom,
// combined with a secondary cost h_s minimized in the motions left free
// (chapter section 6.3.3.2, [6.90]-[6.100]).
//
//   e1 = C (s - s*)                          C: m x k, rank m           [6.90]
//   e  = W+ e1 + (I6 - W+ W) e2              e2 = (dh_s/dr)^T           [6.92]
//   v  = -lambda e - de/dt                                              [6.97]
//   de/dt = W+ de1/dt + (I6 - W+ W) de2/dt                              [6.100]
//
// W (m x 6, rank m) has Ker W = Ker L_s, so P = I6 - W+ W is the orthogonal
// projector onto Ker L_s [6.93]: the secondary term moves the camera only
// along motions that leave s unchanged (to first order). With C = I_m (k = m)
// or C = W L+ [6.98], and W, L-hat exact, s_dot = L v = -lambda (s - s*).
//
// All matrices are in the control frame; twists are (v, omega).
#pragma once

#include "servosim/math/linalg.hpp"
#include "servosim/math/types.hpp"

namespace servosim {

// W, W+ and the projector P of one L-hat (k x 6).
struct HybridTask {
  int k = 0;          // rows of L-hat
  int m = 0;          // rank of L-hat: the degrees of freedom the visual task controls
  double cond = 0.0;  // its condition number, rows scaled to unit norm (+inf when m < min(k, 6))
  MatrixX W;          // m x 6, Ker W = Ker L-hat
  MatrixX W_pinv;     // 6 x m, W+
  Matrix6 P = Matrix6::Identity();  // I6 - W+ W [6.93], zero when m = 6
};

// W from L-hat as in section 6.3.3.2:
//   rank m = k (full row rank):  W = L-hat;
//   m = 6:                       W = I6 (no secondary task is possible: P = 0);
//   otherwise:                   the m rows of W are an orthonormal basis of
//                                the row space of L-hat (its first m right
//                                singular vectors), so W+ = W^T.
// The rank and condition number are task_rank_and_condition(L_hat, rel_tol)
// (engine/math/linalg.hpp, the project's one singularity test). Throws std::invalid_argument
// when L-hat is empty, not finite, or of rank 0 (no visual task at all).
HybridTask hybrid_task(const MatrixX& L_hat, double rel_tol = kDefaultRankTolerance);

// C of e1 = C (s - s*) [6.90] (m x k): I_m when k = m ("it is much better to
// choose C = I_m if the visual data are not redundant"), else C = W L+ [6.98]
// with L = L_for_C (k x 6): L-hat at s* for the chapter's constant choice, or
// the current L-hat when W and C are recomputed at each iteration (as in Fig.
// 6.21). Throws std::invalid_argument when L_for_C is not k x 6 or not finite.
MatrixX hybrid_combination(const HybridTask& task, const MatrixX& L_for_C);

// The secondary task: e2 = gradient^T of h_s and, when the task knows it, its
// time derivative de2/dt (6-vectors, control frame).
struct SecondaryTask {
  Vector6 e2 = Vector6::Zero();
  Vector6 de2_dt = Vector6::Zero();
};

// A motion at the constant twist v2 (Fig. 6.21: constant rotation speeds).
// It is the cost h_s = 1/2 |r - r2(t)|^2 of following a reference r2 moving at
// v2, taken on its trajectory: e2 = r - r2 = 0 and de2/dt = -dr2/dt = -v2, so
// [6.97] with [6.100] gives v = -lambda W+ e1 + P v2. The secondary motion is
// the projected v2 whatever the gain (with e2 = -v2/lambda it would vary with
// an adaptive lambda), and it goes through de/dt, the term [6.100] provides
// for a secondary task whose de2/dt is known.
SecondaryTask constant_velocity_secondary(const Vector6& v2);

// Keeping secondary image features at zero (for image points: at the image
// centre): h_s = beta/2 |s2|^2, so e2 = (dh_s/dr)^T = beta L2^T s2 (s2: k2,
// L2: k2 x 6) and de2/dt = 0 for a static scene. beta >= 0 weighs the cost
// against lambda. Throws std::invalid_argument on mismatched sizes, k2 = 0,
// non-finite values or beta < 0.
SecondaryTask centring_secondary(const VectorX& s2, const MatrixX& L2, double beta);

// e = W+ e1 + P e2 [6.92]. Throws std::invalid_argument when e1 has not m rows.
Vector6 hybrid_task_function(const HybridTask& task, const VectorX& e1, const Vector6& e2);

// v = -lambda e - de/dt [6.97] with de/dt = W+ de1/dt + P de2/dt [6.100].
// de1_dt (m) is the estimated partial derivative of e1 due to a moving target;
// empty means zero (unknown). Throws std::invalid_argument on wrong sizes or a
// lambda that is not finite and >= 0.
Vector6 hybrid_velocity(const HybridTask& task, const VectorX& e1, const SecondaryTask& secondary, double lambda,
                        const VectorX& de1_dt = VectorX());

}  // namespace servosim
