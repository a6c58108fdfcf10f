// Common fixed-size types. Twists are (v, omega): translation first, SI units.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace servosim {

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using VectorX = Eigen::VectorXd;
using MatrixX = Eigen::MatrixXd;

// A row of an interaction matrix, and a k x 6 interaction matrix.
using RowVector6 = Eigen::Matrix<double, 1, 6>;
template <int K>
using InteractionMatrix = Eigen::Matrix<double, K, 6>;
using InteractionMatrixX = Eigen::Matrix<double, Eigen::Dynamic, 6>;

// A rigid transform aMb: the pose of frame b expressed in frame a.
using Pose = Eigen::Isometry3d;

}  // namespace servosim
