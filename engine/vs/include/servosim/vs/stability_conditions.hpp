// The chapter's sufficient conditions for the decrease of ||e|| under a law
// with model errors [6.60]-[6.84]: a product M of the true interaction matrix
// L (L_s) and the controller's model L-hat, positive definite, i.e. the
// smallest eigenvalue of its symmetric part (M + M^T) / 2 above 0
// (x^T M x > 0 for x != 0). All matrices in the control frame.
//   [6.66] C L (C L-hat)^-1          any C of the law (6 x k), C L-hat invertible;
//   [6.68] L L-hat^-1                k = 6, C = I [6.67];
//   [6.81] L-hat*+ L                 C = L-hat+ at s = s* [6.77], the law [6.79];
//   [6.83] L-hat+ L                  C = L-hat+ at s [6.82], the law [6.83]
//                                    ([6.66] for that C; the text notes that
//                                    C varies, so only local stability follows).
// A condition needs L (a sensor that gives its exact L_true); an inverse
// needs a matrix of full rank by the project's rank test, and a product
// singular by it cannot be positive definite: both are "not applicable".
#pragma once

#include <string>
#include <vector>

#include "servosim/math/linalg.hpp"
#include "servosim/math/types.hpp"

namespace servosim {

// The smallest eigenvalue of (M + M^T) / 2 (M square).
double min_symmetric_eigenvalue(const MatrixX& M);

struct StabilityCondition {
  std::string equation;  // "[6.66]"
  std::string product;   // "C L (C L_hat)^-1"
  bool applicable = false;
  std::string reason;    // why not applicable; "" otherwise
  MatrixX M;             // the product (6 x 6) when applicable
  double min_eigenvalue = 0.0;  // of its symmetric part
  bool holds = false;    // min_eigenvalue > 0
};

struct StabilityInputs {
  MatrixX C;           // 6 x k: the law's control matrix (v = -lambda C e); empty: the law gives none
  MatrixX L_hat;       // k x 6, the model at s
  MatrixX L_hat_star;  // k x 6, the model at s*
  MatrixX L_true;      // k x 6, exact; empty: not given
};

// The four conditions above, in that order.
std::vector<StabilityCondition> stability_conditions(const StabilityInputs& in,
                                                     double rel_tol = kDefaultRankTolerance);

}  // namespace servosim
