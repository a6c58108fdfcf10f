// Argument checks that never compile out. A failed check throws
// std::invalid_argument whose message names who complained, what was expected
// and the value that was given: "point_feature: depth Z must be > 0 (got -0.5)".
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <string>
#include <string_view>

namespace servosim {

[[noreturn]] void throw_invalid(std::string_view who, std::string_view what);
[[noreturn]] void throw_invalid(std::string_view who, std::string_view what, double value);

// Throws "who: what (got value)" unless ok.
inline void require(bool ok, std::string_view who, std::string_view what, double value) {
  if (!ok) throw_invalid(who, what, value);
}
inline void require(bool ok, std::string_view who, std::string_view what) {
  if (!ok) throw_invalid(who, what);
}

inline void require_finite(double value, std::string_view who, std::string_view name) {
  if (!std::isfinite(value)) throw_invalid(who, std::string(name) + " must be finite", value);
}

// Throws naming the first non-finite coefficient of m.
template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& m, std::string_view who, std::string_view name) {
  if (m.allFinite()) return;
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      if (!std::isfinite(m(i, j)))
        throw_invalid(who, std::string(name) + "(" + std::to_string(i) + "," + std::to_string(j) +
                               ") must be finite", m(i, j));
  throw_invalid(who, std::string(name) + " must be finite");
}

// |n| = 1 within tol.
template <typename Derived>
void require_unit(const Eigen::MatrixBase<Derived>& n, std::string_view who, std::string_view name,
                  double tol = 1e-9) {
  require_finite(n, who, name);
  const double norm = n.norm();
  require(std::abs(norm - 1.0) <= tol, who, std::string(name) + " must be a unit vector, its norm", norm);
}

}  // namespace servosim
