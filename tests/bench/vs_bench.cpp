// Micro-benchmarks of the interaction-matrix library (README "Performance").
// The reference: ViSP 3.5 takes ~6 us for vpServo::computeControlLaw on 4
// points and ~2.7 us for an 8x6 pseudo-inverse on these 2-core machines.
#include <benchmark/benchmark.h>

#include <Eigen/SVD>

#include "servosim/math/linalg.hpp"
#include "servosim/math/se3.hpp"
#include "servosim/math/theta_u.hpp"
#include "servosim/vs/image_moments.hpp"
#include "servosim/vs/point_feature.hpp"

namespace {

using namespace servosim;

// The standard 4-point task: square of side 0.2 m seen from the tutorial's
// initial pose cMo = (0.15, -0.1, 1.0), thetaU = (10, -10, 50) deg.
struct FourPoints {
  Eigen::Matrix<double, 8, 1> s, s_star;
  Eigen::Matrix<double, 4, 1> Z;
  FourPoints() {
    const Vector3 P[4] = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
    Pose cMo = Pose::Identity();
    cMo.linear() = rotation_from_theta_u(Vector3(10, -10, 50) * M_PI / 180.0);
    cMo.translation() = Vector3(0.15, -0.1, 1.0);
    for (int i = 0; i < 4; ++i) {
      const Vector3 X = cMo * P[i];
      s.segment<2>(2 * i) << X.x() / X.z(), X.y() / X.z();
      Z(i) = X.z();
      s_star.segment<2>(2 * i) = P[i].head<2>() / 0.75;
    }
  }
};

void BM_FourPointInteraction(benchmark::State& state) {
  FourPoints f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.s);
    InteractionMatrix<8> L = points_interaction<4>(f.s, f.Z);  // [6.16] x 4
    benchmark::DoNotOptimize(L);
  }
}
BENCHMARK(BM_FourPointInteraction);

void BM_PolygonAreaCentroidOrientation(benchmark::State& state) {
  Eigen::Matrix<double, 2, 4> v;
  v << -0.12, 0.11, 0.14, -0.1, -0.09, -0.12, 0.1, 0.13;
  const InverseDepthPlane plane{0.05, -0.02, 1.0 / 0.8};
  for (auto _ : state) {
    benchmark::DoNotOptimize(v);
    // Order 3: the orientation's L needs moments up to order 3 [6.40].
    const Moments m = Moments::of_polygon(v, 3);
    const Feature<3> ac = m.area_centroid_feature(plane);  // [6.34]
    const Feature<1> alpha = m.orientation_feature(plane);  // [6.39]-[6.40]
    benchmark::DoNotOptimize(ac);
    benchmark::DoNotOptimize(alpha);
  }
}
BENCHMARK(BM_PolygonAreaCentroidOrientation);

// One control-law evaluation v = -lambda L+ (s - s*) for 4 points (8x6): L,
// its pseudo-inverse and the velocity, the figure to compare with ViSP. Run
// with the fast QR path and with the SVD one (its fallback), for comparison
// with ViSP's 8x6 pseudo-inverse.
template <typename PseudoInverse>
void BM_FourPointControlLaw(benchmark::State& state, PseudoInverse pinv) {
  FourPoints f;
  const double lambda = 0.5;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.s);
    const InteractionMatrix<8> L = points_interaction<4>(f.s, f.Z);
    const Eigen::Matrix<double, 6, 8> L_pinv = pinv(L);
    const Vector6 v = -lambda * (L_pinv * (f.s - f.s_star));
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK_CAPTURE(BM_FourPointControlLaw, qr, [](const InteractionMatrix<8>& L) { return pseudo_inverse_tall(L); });
BENCHMARK_CAPTURE(BM_FourPointControlLaw, svd, [](const InteractionMatrix<8>& L) { return pseudo_inverse(L); });

void BM_PseudoInverse8x6(benchmark::State& state) {
  FourPoints f;
  const InteractionMatrix<8> L = points_interaction<4>(f.s, f.Z);
  for (auto _ : state) {
    benchmark::DoNotOptimize(L);
    const Eigen::Matrix<double, 6, 8> L_pinv = pseudo_inverse_tall(L);
    benchmark::DoNotOptimize(L_pinv);
  }
}
BENCHMARK(BM_PseudoInverse8x6);

}  // namespace

BENCHMARK_MAIN();
