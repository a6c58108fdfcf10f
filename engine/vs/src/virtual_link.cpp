#include "servosim/vs/virtual_link.hpp"


#include <cmath>
#include <sstream>

namespace servosim {

namespace {

Matrix3 skew(const Vector3& w) {
  Matrix3 S;
  S << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return S;
}

// The number of singular values above kLinkTolerance (absolute: the
// matrices here are blocks of an orthonormal basis, sigma <= 1).
int count_above(const Eigen::VectorXd& sigma) {
  int r = 0;
  for (Eigen::Index i = 0; i < sigma.size(); ++i) r += sigma(i) > kLinkTolerance ? 1 : 0;
  return r;
}

// An orthonormal basis of the null space of B (3 x N), as N x n coefficients.
MatrixX null_coefficients(const MatrixX& B) {
  const Eigen::Index n = B.cols();
  if (n == 0) return MatrixX(0, 0);
  const SvdFactors svd = svd_factors(B);
  return svd.V.rightCols(n - count_above(svd.sigma));
}

std::string triple(int N, int T, int R) {
  std::ostringstream os;
  os << "(N, T, R) = (" << N << ", " << T << ", " << R << ")";
  return os.str();
}

}  // namespace

const char* link_name(LinkName name) {
  switch (name) {
    case LinkName::Rigid: return "rigid";
    case LinkName::Prismatic: return "prismatic";
    case LinkName::Rotoid: return "rotoid";
    case LinkName::SlidingPivot: return "sliding pivot";
    case LinkName::PlanarRest: return "planar rest";
    case LinkName::PivotBall: return "pivot ball";
    case LinkName::Rectilinear: return "rectilinear";
    case LinkName::AnnulateLinear: return "annulate linear";
    case LinkName::Punctual: return "punctual";
    case LinkName::None: break;
  }
  return "none of these";
}

VirtualLink classify_kernel(const MatrixX& K_in) {
  VirtualLink out;
  MatrixX K(6, 0);
  if (K_in.cols() > 0) {
    const SvdFactors svd = svd_factors(K_in);
    const Eigen::VectorXd& sigma = svd.sigma;
    int r = 0;
    for (Eigen::Index i = 0; i < sigma.size(); ++i) r += sigma(i) > kLinkTolerance * sigma(0) ? 1 : 0;
    K = svd.U.leftCols(r);
  }
  const int N = static_cast<int>(K.cols());
  const MatrixX Kv = K.topRows(3), Kw = K.bottomRows(3);
  out.N = N;
  out.kernel = K;
  out.rotations = K * null_coefficients(Kv);
  out.translations = K * null_coefficients(Kw);
  out.T = static_cast<int>(out.translations.cols());
  out.R = N - out.T;
  const int T = out.T, R = out.R;

  // The free translations' directions (3 x T, orthonormal) and the
  // rotations' axis directions (3 x R, orthonormal: the range of Kw).
  MatrixX Td(3, 0), W(3, 0);
  if (T > 0) Td = svd_factors(out.translations.topRows(3)).U.leftCols(T);  // the range of the translations (rank T)
  if (R > 0) W = svd_factors(Kw).U.leftCols(R);
  const Matrix3 Pi = Matrix3::Identity() - Td * Td.transpose();  // onto what the translations do not reach

  // A common point Q, q = Q - P: every kernel twist is a pure rotation about
  // an axis through Q plus free translations, v = omega x (P - Q) + t, i.e.
  // Pi (v + [omega]x q) = 0 for each basis twist: least squares in q.
  if (R > 0) {
    MatrixX A(3 * N, 3);
    VectorX b(3 * N);
    for (int j = 0; j < N; ++j) {
      A.middleRows(3 * j, 3) = Pi * skew(Kw.col(j));
      b.segment(3 * j, 3) = -Pi * Kv.col(j);
    }
    const Vector3 q = pseudo_inverse(A, kLinkTolerance) * b;
    out.centre = q;
    out.centre_residual = (A * q - b).norm();
    out.has_centre = out.centre_residual <= kLinkTolerance * (1.0 + q.norm());
  }

  struct Entry {
    int N, T, R;
    LinkName name;
  };
  static const Entry kTable[] = {  // Fig. 6.20
      {0, 0, 0, LinkName::Rigid},       {1, 1, 0, LinkName::Prismatic},      {1, 0, 1, LinkName::Rotoid},
      {2, 1, 1, LinkName::SlidingPivot}, {3, 2, 1, LinkName::PlanarRest},    {3, 0, 3, LinkName::PivotBall},
      {4, 2, 2, LinkName::Rectilinear}, {4, 1, 3, LinkName::AnnulateLinear}, {5, 2, 3, LinkName::Punctual}};
  LinkName candidate = LinkName::None;
  for (const Entry& e : kTable)
    if (e.N == N && e.T == T && e.R == R) candidate = e.name;
  if (candidate == LinkName::None) {
    out.reason = triple(N, T, R) + " is not a link of Fig. 6.20";
    return out;
  }
  if (R > 0 && !out.has_centre) {
    std::ostringstream os;
    os << "the free rotations are not rotations about axes through one point, modulo the free translations "
          "(a screw motion with a pitch; residual "
       << out.centre_residual << ")";
    out.reason = os.str();
    return out;
  }
  std::string shape;
  switch (candidate) {
    case LinkName::SlidingPivot:
      if (Vector3(Td.col(0)).cross(Vector3(W.col(0))).norm() > kLinkTolerance) shape = "the translation is not along the rotation axis";
      break;
    case LinkName::PlanarRest:
      if ((Td.transpose() * W.col(0)).norm() > kLinkTolerance)
        shape = "the rotation axis is not normal to the plane of the two translations";
      break;
    case LinkName::Rectilinear: {
      // One axis along the plane's normal; the other, orthogonal to it, then lies in the plane.
      const Vector3 n = Vector3(Td.col(0)).cross(Vector3(Td.col(1)));
      if ((n - W * (W.transpose() * n)).norm() > kLinkTolerance)
        shape = "no rotation axis is normal to the plane of the two translations";
      break;
    }
    default:  // rigid, prismatic; rotoid, pivot ball, annulate linear, punctual: the common point suffices
      break;
  }
  if (!shape.empty()) {
    out.reason = triple(N, T, R) + " as a " + link_name(candidate) + ", but " + shape;
    return out;
  }
  out.name = candidate;
  return out;
}

VirtualLink virtual_link(const MatrixX& L, double rel_tol) {
  MatrixX scaled = L;  // as task_rank_and_condition() scales it: the same rank, the same kernel
  for (Eigen::Index r = 0; r < scaled.rows(); ++r) {
    const double n = scaled.row(r).norm();
    if (n > 0.0) scaled.row(r) /= n;
  }
  return classify_kernel(kernel_basis(scaled, rel_tol));
}

MatrixX echelon_basis(const MatrixX& K) {
  MatrixX A = K.transpose();  // N x 6
  const Eigen::Index n = A.rows();
  Eigen::Index pivot_row = 0;
  for (Eigen::Index c = 0; c < A.cols() && pivot_row < n; ++c) {
    Eigen::Index best = pivot_row;
    for (Eigen::Index r = pivot_row + 1; r < n; ++r)
      if (std::abs(A(r, c)) > std::abs(A(best, c))) best = r;
    if (std::abs(A(best, c)) <= kLinkTolerance) continue;
    A.row(best).swap(A.row(pivot_row));
    A.row(pivot_row) /= A(pivot_row, c);
    for (Eigen::Index r = 0; r < n; ++r)
      if (r != pivot_row) A.row(r) -= A(r, c) * A.row(pivot_row);
    ++pivot_row;
  }
  for (Eigen::Index i = 0; i < A.size(); ++i)
    if (std::abs(A.data()[i]) < 1e-12) A.data()[i] = 0.0;
  return A.transpose();
}

}  // namespace servosim
