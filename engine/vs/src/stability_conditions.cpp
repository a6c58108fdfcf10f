#include "servosim/vs/stability_conditions.hpp"


#include <sstream>

namespace servosim {

namespace {

std::string rank_text(const char* what, int r, int n) {
  std::ostringstream os;
  os << what << " has rank " << r << " < " << n;
  return os.str();
}

// Fills c from M, or says why not: a singular product is not positive definite.
void judge(StabilityCondition& c, const MatrixX& M, double rel_tol) {
  const int r = task_rank_and_condition(M, rel_tol).rank;
  if (r < M.rows()) {
    c.reason = rank_text("the product", r, static_cast<int>(M.rows())) + ": it cannot be positive definite";
    return;
  }
  c.applicable = true;
  c.M = M;
  c.min_eigenvalue = min_symmetric_eigenvalue(M);
  c.holds = c.min_eigenvalue > 0.0;
}

}  // namespace

double min_symmetric_eigenvalue(const MatrixX& M) {
  return symmetric_eigenvalues(MatrixX(0.5 * (M + M.transpose())))(0);
}

std::vector<StabilityCondition> stability_conditions(const StabilityInputs& in, double rel_tol) {
  const Eigen::Index k = in.L_hat.rows();
  const bool have_L = in.L_true.size() > 0;
  const char* no_L = "no exact L: a sensor gives no L_true";
  std::vector<StabilityCondition> out(4);
  out[0].equation = "[6.66]";
  out[0].product = "C L (C L_hat)^-1";
  out[1].equation = "[6.68]";
  out[1].product = "L L_hat^-1";
  out[2].equation = "[6.81]";
  out[2].product = "L_hat*+ L";
  out[3].equation = "[6.83]";
  out[3].product = "L_hat+ L";

  // [6.66], C the law's
  if (in.C.size() == 0) {
    out[0].reason = "the controller gives no control matrix C";
  } else if (!have_L) {
    out[0].reason = no_L;
  } else {
    const MatrixX CL_hat = in.C * in.L_hat;
    const int r = task_rank_and_condition(CL_hat, rel_tol).rank;
    if (r < 6)
      out[0].reason = rank_text("C L_hat", r, 6) + ": no inverse";
    else
      judge(out[0], in.C * in.L_true * CL_hat.inverse(), rel_tol);
  }
  // [6.68], k = 6
  if (k != 6) {
    out[1].reason = "k = " + std::to_string(k) + ", not 6: L_hat is not square";
  } else if (!have_L) {
    out[1].reason = no_L;
  } else {
    const int r = task_rank_and_condition(in.L_hat, rel_tol).rank;
    if (r < 6)
      out[1].reason = rank_text("L_hat", r, 6) + ": no inverse";
    else
      judge(out[1], in.L_true * in.L_hat.inverse(), rel_tol);
  }
  // [6.81] and [6.83]: pseudo-inverses of the model at s* and at s
  for (const auto& [c, model, name] : {std::make_tuple(&out[2], &in.L_hat_star, "L_hat*"),
                                       std::make_tuple(&out[3], &in.L_hat, "L_hat")}) {
    if (!have_L) {
      c->reason = no_L;
      continue;
    }
    const int r = task_rank_and_condition(*model, rel_tol).rank;
    if (r < 6) {
      c->reason = rank_text(name, r, 6) + ": the product is singular and cannot be positive definite";
      continue;
    }
    judge(*c, pseudo_inverse(*model, rel_tol) * in.L_true, rel_tol);
  }
  return out;
}

}  // namespace servosim
