#include "servosim/vs/tracking.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "finite_difference.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/control_law.hpp"
#include "servosim/vs/point_feature.hpp"

namespace servosim {
namespace {

// --- KalmanCv ------------------------------------------------------------------------

void expect_symmetric_positive(const Eigen::Matrix2d& P, int step) {
  EXPECT_EQ(P(0, 1), P(1, 0)) << "step " << step;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(P);
  EXPECT_GT(eig.eigenvalues()(0), 0.0) << "step " << step << "\n" << P;
}

TEST(KalmanCv, FirstCorrectionMatchesTheTextbookEquations) {
  const double q = 0.3, r = 0.05, sr = 2.0, dt = 0.04;
  KalmanCv kf(q, r, sr);
  kf.update(VectorX::Constant(1, 1.0), dt);
  kf.update(VectorX::Constant(1, 1.2), dt);
  // By hand: P0 = diag(r^2, sr^2), x0 = (1, 0); P- = F P0 F^T + Q; K = P- H^T / (H P- H^T + r^2).
  const double p00 = r * r + dt * dt * sr * sr + q * dt * dt * dt / 3.0;
  const double p01 = dt * sr * sr + q * dt * dt / 2.0;
  const double p11 = sr * sr + q * dt;
  const double k0 = p00 / (p00 + r * r), k1 = p01 / (p00 + r * r);
  EXPECT_NEAR(kf.gain()(0), k0, 1e-14);
  EXPECT_NEAR(kf.gain()(1), k1, 1e-14);
  EXPECT_NEAR(kf.value()(0), 1.0 + k0 * 0.2, 1e-14);
  EXPECT_NEAR(kf.rate()(0), k1 * 0.2, 1e-14);
  // P+ = (I - K H) P-.
  EXPECT_NEAR(kf.covariance()(0, 0), (1 - k0) * p00, 1e-14);
  EXPECT_NEAR(kf.covariance()(0, 1), (1 - k0) * p01, 1e-14);
  EXPECT_NEAR(kf.covariance()(1, 1), p11 - k1 * p01, 1e-12);
}

TEST(KalmanCv, ConvergesToAConstantAndSmoothsNoise) {
  const double dt = 0.04;
  KalmanCv kf(1e-3, 0.05);
  auto rng = test::seeded_rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  const Eigen::Vector3d c(0.3, -1.2, 0.0);
  double sq_err = 0.0, sq_noise = 0.0;
  int count = 0;
  for (int j = 0; j < 3000; ++j) {
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    kf.update(c + n, dt);
    expect_symmetric_positive(kf.covariance(), j);
    if (j >= 1000) {
      sq_err += (kf.value() - c).squaredNorm();
      sq_noise += n.squaredNorm();
      ++count;
    }
  }
  const double rms_err = std::sqrt(sq_err / count), rms_noise = std::sqrt(sq_noise / count);
  EXPECT_LT(rms_err, 0.3 * rms_noise) << "rms error " << rms_err << ", rms noise " << rms_noise;

  // Noise-free: the estimate converges to the constant and its rate to zero.
  KalmanCv exact(1e-3, 0.05);
  for (int j = 0; j < 3000; ++j) exact.update(c, dt);
  EXPECT_LT((exact.value() - VectorX(c)).norm(), 1e-9);
  EXPECT_LT(exact.rate().norm(), 1e-9);
}

TEST(KalmanCv, TracksARampAndLagsAParabolaByABoundedAmount) {
  const double dt = 0.04, q = 0.1, r = 0.02;
  // Ramp z = 0.5 - 0.8 t: no steady-state lag and the rate is found.
  KalmanCv ramp(q, r);
  double lag_ramp = 0.0;
  for (int j = 0; j < 1000; ++j) {
    const double t = j * dt;
    ramp.update(VectorX::Constant(1, 0.5 - 0.8 * t), dt);
    expect_symmetric_positive(ramp.covariance(), j);
    lag_ramp = std::abs(ramp.value()(0) - (0.5 - 0.8 * t));
  }
  EXPECT_LT(lag_ramp, 1e-9);
  EXPECT_NEAR(ramp.rate()(0), -0.8, 1e-9);

  // Parabola z = a t^2 / 2: the lag settles to a constant (it does not grow)
  // that scales as a and shrinks with a larger q / r^2.
  auto parabola_lag = [&](double a, double q_) {
    KalmanCv kf(q_, r);
    std::vector<double> lag;
    for (int j = 0; j < 2000; ++j) {
      const double t = j * dt;
      kf.update(VectorX::Constant(1, 0.5 * a * t * t), dt);
      lag.push_back(0.5 * a * t * t - kf.value()(0));
    }
    return lag;
  };
  const std::vector<double> lag = parabola_lag(0.3, q);
  const double settled = lag.back();
  EXPECT_GT(settled, 0.0);  // behind the signal
  for (std::size_t j = 1000; j < lag.size(); ++j) EXPECT_NEAR(lag[j], settled, 1e-6 * std::abs(settled) + 1e-12);
  const double max_lag = *std::max_element(lag.begin(), lag.end());
  EXPECT_LT(max_lag, 0.3 * 0.5 * 10.0 * 10.0) << "bounded well below the signal after 10 s";
  EXPECT_NEAR(parabola_lag(0.6, q).back() / settled, 2.0, 1e-6);
  EXPECT_LT(parabola_lag(0.3, 10.0 * q).back(), settled);
}

TEST(KalmanCv, BadInputThrows) {
  EXPECT_THROW(KalmanCv(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(KalmanCv(0.1, -1.0), std::invalid_argument);
  KalmanCv kf(0.1, 0.1);
  EXPECT_THROW(kf.update(VectorX::Zero(2), 0.0), std::invalid_argument);
  kf.update(VectorX::Zero(2), 0.04);
  EXPECT_THROW(kf.update(VectorX::Zero(3), 0.04), std::invalid_argument);
  EXPECT_THROW(kf.update(VectorX::Constant(2, std::nan("")), 0.04), std::invalid_argument);
  kf.reset();
  kf.update(VectorX::Zero(3), 0.04);
  EXPECT_EQ(kf.value().size(), 3);
}

// --- IntegralEstimator [6.101] ---------------------------------------------------------

TEST(IntegralEstimator, IsMuTimesTheSumOfPastErrors) {
  auto rng = test::seeded_rng(12);
  std::normal_distribution<double> n(0.0, 1.0);
  const double mu = 0.07;
  IntegralEstimator integ(mu);
  EXPECT_EQ(integ.estimate().size(), 0);
  VectorX sum = VectorX::Zero(4);
  for (int j = 0; j < 50; ++j) {
    VectorX e(4);
    for (int i = 0; i < 4; ++i) e(i) = n(rng);
    integ.accumulate(e);
    sum += e;
    EXPECT_LT((integ.estimate() - mu * sum).norm(), 1e-12);
  }
  EXPECT_THROW(integ.accumulate(VectorX::Zero(3)), std::invalid_argument);
  EXPECT_THROW(IntegralEstimator(-0.1), std::invalid_argument);
}

// --- a 4-point target, pure-math loop ------------------------------------------------

const std::vector<Vector3> kSquare = {Vector3(-0.1, -0.1, 0.0), Vector3(0.1, -0.1, 0.0), Vector3(0.1, 0.1, 0.0),
                                      Vector3(-0.1, 0.1, 0.0)};

struct PointsView {
  VectorX s;
  MatrixX L;
};

PointsView view(const Pose& cMo) {
  PointsView out{VectorX(8), MatrixX(8, 6)};
  for (int i = 0; i < 4; ++i) {
    const Feature<2> f = point_feature(cMo * kSquare[i]);
    out.s.segment<2>(2 * i) = f.s;
    out.L.middleRows<2>(2 * i) = f.L;
  }
  return out;
}

// The target, 1 m in front of the desired camera and slightly tilted, moves
// at target_velocity (world frame) from t = 0.
struct Scenario {
  Pose wMo0;
  Vector3 target_velocity = Vector3(0.05, 0.0, 0.0);
  Pose wMc0;  // the camera starts at its desired pose relative to the target
  Pose cMo_star;

  Scenario() {
    cMo_star = Pose::Identity();
    cMo_star.linear() = rotation_from_theta_u(Vector3(0.1, -0.15, 0.05));
    cMo_star.translation() = Vector3(0.02, -0.03, 1.0);
    wMc0 = Pose::Identity();
    wMc0.linear() = rotation_from_theta_u(Vector3(-0.1, 0.2, 0.3));
    wMo0 = wMc0 * cMo_star;
  }
  Pose wMo(double t) const {
    Pose M = wMo0;
    M.translation() += t * target_velocity;
    return M;
  }
};

enum class Law { Plain, Integral, Kalman };

struct TrackingRun {
  std::vector<double> e_norm;
  VectorX e_last;
  VectorX estimate_last;
  Pose wMc_last;  // the camera when e_last was measured, at t_last
  double t_last = 0.0;
};

TrackingRun run_tracking(const Scenario& sc, Law law, double lambda, double dt, int iterations, double mu,
                         double q, double r) {
  const PointsView star = view(sc.cMo_star);
  IntegralEstimator integ(mu);
  MotionEstimator motion(q, r);
  Pose wMc = sc.wMc0;
  Vector6 v_applied = Vector6::Zero();
  TrackingRun out;
  for (int k = 0; k < iterations; ++k) {
    const double t = k * dt;
    const PointsView cur = view(wMc.inverse() * sc.wMo(t));
    const VectorX e = cur.s - star.s;
    Regulator<Eigen::Dynamic> regulator(Combination::Current, static_cast<int>(e.size()));  // C = L+, exact depths
    EXPECT_TRUE(regulator.update(cur.L, cur.L));
    VectorX estimate;
    switch (law) {
      case Law::Plain: break;
      case Law::Integral:
        estimate = integ.estimate();  // I_k; empty (zero) before the first accumulate: I_0 = 0
        integ.accumulate(e);
        break;
      case Law::Kalman:
        motion.update(e, cur.L, v_applied, dt);
        estimate = motion.estimate();
        break;
    }
    // v = -C (lambda e + de/dt_hat) [6.64], as the tracking plugin applies it.
    const Vector6 v = estimate.size() == 0 ? regulator.velocity(lambda, e) : regulator.velocity(lambda, e, estimate);
    out.e_norm.push_back(e.norm());
    out.e_last = e;
    out.estimate_last = estimate;
    out.wMc_last = wMc;
    out.t_last = t;
    wMc = wMc * se3_exp(v * dt);
    v_applied = v;
  }
  return out;
}

constexpr double kLambda = 0.5, kDt = 0.04;
constexpr double kMu = 0.0025;            // ~ lambda^2 dt / 4: the integral loop's critical damping
constexpr double kQ = 1e-2, kR = 1e-3;    // Kalman process and measurement noise

// de/dt of the target alone (camera still), by a central difference on the true features.
VectorX target_feature_velocity(const Scenario& sc, const Pose& wMc, double t) {
  const double h = 1e-5;
  return (view(wMc.inverse() * sc.wMo(t + h)).s - view(wMc.inverse() * sc.wMo(t - h)).s) / (2 * h);
}

TEST(Tracking, PlainLawKeepsTheDragErrorDeDtOverLambda) {
  const Scenario sc;
  const TrackingRun run = run_tracking(sc, Law::Plain, kLambda, kDt, 800, kMu, kQ, kR);
  const double drag = run.e_last.norm();
  EXPECT_GT(drag, 1e-3);
  // Steady state of e_dot = -lambda e + de/dt: e = (1/lambda) de/dt, with
  // de/dt the target's own feature velocity seen from the final camera pose.
  const VectorX de_dt = target_feature_velocity(sc, run.wMc_last, run.t_last);
  EXPECT_LT((run.e_last - de_dt / kLambda).norm(), 0.05 * de_dt.norm() / kLambda)
      << run.e_last.transpose() << "\n" << (de_dt / kLambda).transpose();
  // The drag does not decay: the last 200 iterations stay at it.
  for (std::size_t k = run.e_norm.size() - 200; k < run.e_norm.size(); ++k)
    EXPECT_NEAR(run.e_norm[k], drag, 0.01 * drag) << k;
}

TEST(Tracking, IntegralAndKalmanLawsRemoveTheDragError) {
  // The integrator's loop (e, I) has the characteristic polynomial
  // (z - 1 + lambda dt)(z - 1) + mu dt: its slowest pole is at best
  // 1 - lambda dt / 2 (critical damping, mu = lambda^2 dt / 4), so the integral
  // law removes the drag at the rate lambda / 2 and needs ~1200 iterations at
  // lambda = 0.5, dt = 0.04; the Kalman estimate gives e_dot ~ -lambda e.
  const Scenario sc;
  const int iterations = 1500;
  const TrackingRun plain = run_tracking(sc, Law::Plain, kLambda, kDt, iterations, kMu, kQ, kR);
  const TrackingRun integral = run_tracking(sc, Law::Integral, kLambda, kDt, iterations, kMu, kQ, kR);
  const TrackingRun kalman = run_tracking(sc, Law::Kalman, kLambda, kDt, iterations, kMu, kQ, kR);
  EXPECT_GT(plain.e_last.norm(), 1e-3);
  EXPECT_LT(integral.e_last.norm(), 1e-4) << "plain drag " << plain.e_last.norm();
  EXPECT_LT(kalman.e_last.norm(), 1e-4) << "plain drag " << plain.e_last.norm();
  EXPECT_LT(kalman.e_norm[300], 1e-4) << "after 300 iterations";
  // At critical damping e ~ t exp(-lambda t / 2): over 100 iterations (4 s) the
  // error shrinks by exp(-1) (1 + 4 s / t), below 1/2 from t = 20 s on.
  for (int k = 500; k + 100 < iterations; k += 100) EXPECT_LT(integral.e_norm[k + 100], 0.5 * integral.e_norm[k]) << k;

  // Both estimates converge to the target's own feature velocity, measured at
  // each run's final camera pose.
  for (const TrackingRun* run : {&integral, &kalman}) {
    const VectorX truth = target_feature_velocity(sc, run->wMc_last, run->t_last);
    EXPECT_LT((run->estimate_last - truth).norm(), 1e-3 * truth.norm())
        << run->estimate_last.transpose() << "\n" << truth.transpose();
  }
}

TEST(MotionEstimator, IsZeroForAStaticTargetAndTheTargetVelocityForAStillCamera) {
  const Scenario sc;
  const double dt = 0.04;
  // A camera moving at a constant twist in front of a static target: the
  // camera's motion explains the feature motion, de/dt_hat ~ 0 (O(dt^2)).
  {
    MotionEstimator est(kQ, kR);
    Vector6 v;
    v << 0.05, -0.02, 0.03, 0.1, -0.05, 0.08;
    Pose wMc = sc.wMc0;
    const PointsView star = view(sc.cMo_star);
    double max_raw = 0.0;
    for (int k = 0; k < 50; ++k) {
      const PointsView cur = view(wMc.inverse() * sc.wMo0);
      est.update(cur.s - star.s, cur.L, k == 0 ? Vector6::Zero() : v, dt);
      if (k > 0) max_raw = std::max(max_raw, est.raw().norm());
      wMc = wMc * se3_exp(v * dt);
    }
    const double feature_speed = (view(sc.cMo_star).L * v).norm();
    EXPECT_LT(max_raw, 1e-3 * feature_speed) << "feature speed " << feature_speed;
    EXPECT_LT(est.estimate().norm(), 1e-3 * feature_speed);
  }
  // A still camera, a moving target: the estimate converges to the central
  // difference of the true features.
  {
    MotionEstimator est(kQ, kR);
    for (int k = 0; k < 200; ++k) {
      const PointsView cur = view(sc.wMc0.inverse() * sc.wMo(k * dt));
      est.update(cur.s, cur.L, Vector6::Zero(), dt);
    }
    const VectorX truth = target_feature_velocity(sc, sc.wMc0, 199 * dt);
    EXPECT_LT((est.estimate() - truth).norm(), 1e-3 * truth.norm()) << est.estimate().transpose() << "\n"
                                                                     << truth.transpose();
  }
}

TEST(Tracking, BadInputThrows) {
  MotionEstimator est(kQ, kR);
  EXPECT_THROW(est.update(VectorX::Zero(8), MatrixX::Zero(7, 6), Vector6::Zero(), 0.04), std::invalid_argument);
  EXPECT_THROW(est.update(VectorX::Zero(8), MatrixX::Zero(8, 6), Vector6::Zero(), 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace servosim
