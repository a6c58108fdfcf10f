// Micro-benchmarks of the interaction-matrix library (README "Performance").
// Where ViSP is installed (SERVOSIM_BENCH_VISP), the control law and the 8x6
// pseudo-inverse are also timed in ViSP 3.5, the reference, on the same
// input in the same run, and the servosim / ViSP ratios printed at the end
// (bench_ratios.hpp).
#include <benchmark/benchmark.h>

#include <Eigen/SVD>

#if SERVOSIM_BENCH_VISP
#include <visp3/core/vpColVector.h>
#include <visp3/core/vpMatrix.h>
#include <visp3/visual_features/vpFeaturePoint.h>
#include <visp3/vs/vpServo.h>
#endif

#include <cmath>
#include <string>
#include <vector>

#include "bench_ratios.hpp"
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

#if SERVOSIM_BENCH_VISP
// The same evaluation in ViSP, as a ViSP program writes it: the 4
// vpFeaturePoint set to (x, y, Z), then vpServo::computeControlLaw() with
// the CURRENT interaction matrix, which computes L from the features, its
// (SVD) pseudo-inverse and v. ViSP does more than ours per call: it keeps
// the task Jacobian, its pseudo-inverse and rank, and forms W+W = J+ J and
// I - W+W (for secondary tasks; all set after a call, through its getters).
// The set-up checks once that ViSP's v is ours.
void BM_FourPointControlLaw_ViSP(benchmark::State& state) {
  FourPoints f;
  const double lambda = 0.5;
  vpFeaturePoint p[4], pd[4];  // vpServo keeps pointers to them: they outlive the task
  vpServo task;
  task.setServo(vpServo::EYEINHAND_CAMERA);
  task.setInteractionMatrixType(vpServo::CURRENT);
  task.setLambda(lambda);
  for (int i = 0; i < 4; ++i) {
    pd[i].buildFrom(f.s_star(2 * i), f.s_star(2 * i + 1), 0.75);
    p[i].buildFrom(f.s(2 * i), f.s(2 * i + 1), f.Z(i));
    task.addFeature(p[i], pd[i]);
  }
  const Vector6 ours = -lambda * (pseudo_inverse(points_interaction<4>(f.s, f.Z)) * (f.s - f.s_star));
  const vpColVector first = task.computeControlLaw();
  for (unsigned i = 0; i < 6; ++i)
    if (!(std::abs(first[i] - ours(static_cast<int>(i))) < 1e-12)) {
      state.SkipWithError("ViSP's velocity is not servosim's: not the same work");
      return;
    }
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.s);
    for (int i = 0; i < 4; ++i) p[i].set_xyZ(f.s(2 * i), f.s(2 * i + 1), f.Z(i));
    vpColVector v = task.computeControlLaw();
    benchmark::DoNotOptimize(v);
  }
}
BENCHMARK(BM_FourPointControlLaw_ViSP);
#endif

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

// The same through the SVD, the algorithm ViSP's pseudo-inverse uses.
void BM_PseudoInverse8x6_SVD(benchmark::State& state) {
  FourPoints f;
  const InteractionMatrix<8> L = points_interaction<4>(f.s, f.Z);
  for (auto _ : state) {
    benchmark::DoNotOptimize(L);
    const Eigen::Matrix<double, 6, 8> L_pinv = pseudo_inverse(L);
    benchmark::DoNotOptimize(L_pinv);
  }
}
BENCHMARK(BM_PseudoInverse8x6_SVD);

#if SERVOSIM_BENCH_VISP
// ViSP's 8x6 pseudo-inverse of the same L, singular values below 1e-6 of the
// largest dropped as ours (kDefaultRankTolerance), into a vpMatrix kept
// across iterations (the overload that can reuse its storage).
void BM_PseudoInverse8x6_ViSP(benchmark::State& state) {
  FourPoints f;
  const InteractionMatrix<8> L = points_interaction<4>(f.s, f.Z);
  vpMatrix L_visp(8, 6), L_pinv;
  for (unsigned r = 0; r < 8; ++r)
    for (unsigned c = 0; c < 6; ++c) L_visp[r][c] = L(static_cast<int>(r), static_cast<int>(c));
  for (auto _ : state) {
    benchmark::DoNotOptimize(L_visp);
    const unsigned rank = L_visp.pseudoInverse(L_pinv, kDefaultRankTolerance);
    benchmark::DoNotOptimize(rank);
    benchmark::DoNotOptimize(L_pinv);
  }
}
BENCHMARK(BM_PseudoInverse8x6_ViSP);
#endif

}  // namespace

int main(int argc, char** argv) {
  std::vector<servosim::bench::RatioPair> pairs;
#if SERVOSIM_BENCH_VISP
  pairs = {{"ViSP: control law, QR pseudo-inverse", "BM_FourPointControlLaw/qr", "BM_FourPointControlLaw_ViSP", ""},
           {"ViSP: control law, SVD pseudo-inverse", "BM_FourPointControlLaw/svd", "BM_FourPointControlLaw_ViSP", ""},
           {"ViSP: 8x6 pseudo-inverse, QR (ViSP: SVD)", "BM_PseudoInverse8x6", "BM_PseudoInverse8x6_ViSP", ""},
           {"ViSP: 8x6 pseudo-inverse, SVD", "BM_PseudoInverse8x6_SVD", "BM_PseudoInverse8x6_ViSP", ""}};
#endif
  return servosim::bench::run_with_ratios(argc, argv, pairs);
}
