// proximity: a set of rangefinders (beams) fixed in the sensor's frame, beam i
// with an origin o_i and a unit direction u_i; s = (d_0, ..., d_{n-1}), the
// distances along the beams to the first surface the host's ray cast meets
// (chapter section 6.4, [6.103]-[6.106]).
//
// Interaction matrix of one beam. Near the hit the surface is the plane
// n . X = c (sensor frame, n unit), so the hit is P = o + d u with
//
//   d = (c - n . o) / (n . u).
//
// Under the sensor's own twist (v, omega) relative to the surface
// (docs/notation.md), a point fixed to the surface moves in the sensor frame
// by X' = -v - omega x X, the normal by n' = -omega x n, and c = n . X (X on
// the plane) by c' = n' . X + n . X' = -n . v (the omega terms cancel). o and
// u are fixed in the sensor frame, so
//
//   d' = (c' - n' . (o + d u)) / (n . u) = -(n . v + (P x n) . omega) / (n . u)
//
//   L_d = -1/(n . u) [ n^T   (P x n)^T ],   P = o + d u.                  (*)
//
// (*) is the same for n and -n. With o = 0, u = z_s it is engine/vs
// rangefinder_interaction (kExact). For a plane perpendicular to the beam,
// n = -u, it is L_d = [ -u^T  (u x o)^T ]: [6.103] for o = 0, u = z_s, and
// [6.105] for u = z_O, o = (X_i, Y_i, Z_i), i.e. [6.103] moved from the beam
// to the frame carrying it by [6.6]; the beams stacked are [6.104], and four
// beams parallel to z on a plane parallel to the tool give the planar rest of
// [6.106]: rank 3, kernel (v_x, v_y, omega_z).
//
// Parameter `normal`, the n of L_hat:
//   hit            the normal the ray cast returns at each hit (ideal);
//   fit            the least-squares plane through this sensor's own hit
//                  points (realistic: needs >= 3 echoes not on one line, and
//                  treats the surface as one plane);
//   perpendicular  n = -u, the chapter's model [6.103] / [6.105]: a model
//                  error on purpose when the surface is tilted.
// L_true is (*) with the true hit normal and the true distance.
//
// No echo is an invalid row, never a fake distance: nothing hit within
// max_range, a hit closer than min_range, an incidence past
// kRangefinderMaxIncidence (the no-echo rule of engine/vs RangefinderReading,
// on the true normal), or a dropout. The measured distance is the true one
// plus Gaussian noise of sigma noise_sigma; dropout and noise are drawn from
// the instance seed, two draws per beam and reading whatever is hit, so the
// same seed gives the same run. s* (computed or learned) is the reference the
// scene sets, not a reading: it has no noise and no dropout.
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "servosim/math/types.hpp"
#include "servosim/sdk.hpp"
#include "servosim/vs/rangefinder_feature.hpp"

namespace servosim::sensors {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
constexpr int kMaxBeams = 64;

std::string text(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// (*) above: L of the distance d along the beam (o, u) to the plane of normal n.
RowVector6 beam_interaction(const Vector3& o, const Vector3& u, double d, const Vector3& n) {
  const Vector3 P = o + d * u;
  RowVector6 L;
  L << n.transpose(), P.cross(n).transpose();
  return -L / n.dot(u);
}

// The engine's one no-echo rule for incidence, applied to a beam of any
// direction: the angle between u and the normal line is that of z_s and
// sn = (|n - (n . u) u|, 0, n . u) in a frame whose z is u.
bool grazing(const Vector3& u, const Vector3& n, double d) {
  const double along = n.dot(u);
  const Vector3 sn = Vector3((n - along * u).norm(), 0.0, along).normalized();
  return !rangefinder_hit(sn, d).has_echo();
}

// The eigen-decomposition of the points' scatter about their centroid
// (eigenvalues ascending): the directions of least and most spread.
Eigen::SelfAdjointEigenSolver<Matrix3> scatter(const std::vector<Vector3>& points) {
  Vector3 c = Vector3::Zero();
  for (const Vector3& p : points) c += p;
  c /= static_cast<double>(points.size());
  Matrix3 S = Matrix3::Zero();
  for (const Vector3& p : points) S += (p - c) * (p - c).transpose();
  return Eigen::SelfAdjointEigenSolver<Matrix3>(S);
}

// The unit normal of the least-squares plane through `points`, or nothing when
// there are fewer than 3 or they lie on one line (no plane is defined).
std::optional<Vector3> fit_normal(const std::vector<Vector3>& points) {
  if (points.size() < 3) return std::nullopt;
  const Eigen::SelfAdjointEigenSolver<Matrix3> es = scatter(points);
  // Eigenvalues ascending: the spread across the best line must be more than
  // 1e-6 of the spread along it.
  if (!(es.eigenvalues()(1) > 1e-12 * es.eigenvalues()(2))) return std::nullopt;
  return es.eigenvectors().col(0);
}

// Uniform and Gaussian draws from a 64-bit Mersenne twister, whose output is
// fixed by the standard; the transforms are ours (the library's distributions
// may differ between implementations), so a seed means one run everywhere.
class Draws {
 public:
  explicit Draws(uint64_t seed) : rng_(seed) {}
  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double gaussian() {  // Box-Muller, one value per call
    const double r = std::sqrt(-2.0 * std::log(1.0 - uniform()));
    return r * std::cos(kTwoPi * uniform());
  }

 private:
  std::mt19937_64 rng_;
};

enum class NormalChoice { Hit, Fit, Perpendicular };  // the declared "hit|fit|perpendicular"

struct Beam {
  Vector3 o, u;
};

std::vector<Vector3> triples(const sdk::Context& ctx, const char* key) {
  const std::vector<double>& v = ctx.numbers(key);
  if (v.size() % 3 != 0)
    throw std::invalid_argument(std::string("proximity: parameter '") + key +
                                "': expected 3 numbers (x, y, z) per beam, got " + std::to_string(v.size()) +
                                " numbers");
  std::vector<Vector3> out;
  for (std::size_t i = 0; i + 2 < v.size(); i += 3) out.emplace_back(v[i], v[i + 1], v[i + 2]);
  return out;
}

std::vector<Beam> read_beams(const sdk::Context& ctx) {
  const std::vector<Vector3> origins = triples(ctx, "origins");
  const std::vector<Vector3> directions = triples(ctx, "directions");
  if (origins.size() != directions.size())
    throw std::invalid_argument("proximity: parameters 'origins' and 'directions': " +
                                std::to_string(origins.size()) + " origins but " +
                                std::to_string(directions.size()) + " directions, expected one of each per beam");
  std::vector<Beam> beams;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const double norm = directions[i].norm();
    if (!(norm > 0.0) || !std::isfinite(norm))
      throw std::invalid_argument("proximity: parameter 'directions': beam " + std::to_string(i) +
                                  " has no direction (the zero vector)");
    beams.push_back({origins[i], directions[i] / norm});  // normalized, as cast_ray does
  }
  return beams;
}

// `fit` needs hit points that span a plane: beams all in one plane hit any
// plane along one line, so that choice can never work with them.
void check_fit_is_possible(const std::vector<Beam>& beams) {
  if (beams.size() < 3)
    throw std::invalid_argument("proximity: parameter 'normal': fit needs at least 3 beams, got " +
                                std::to_string(beams.size()));
  std::vector<Vector3> points;
  for (const Beam& b : beams) {
    points.push_back(b.o);
    points.push_back(b.o + b.u);
  }
  const Eigen::SelfAdjointEigenSolver<Matrix3> es = scatter(points);
  if (!(es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(2)))
    throw std::invalid_argument(
        "proximity: parameter 'normal': fit needs beams that are not all in one plane (such beams hit a plane "
        "along one line, which fits no plane); use hit or perpendicular, or add a beam out of that plane");
}

class Proximity : public sdk::Sensor {
 public:
  explicit Proximity(const sdk::Context& ctx)
      : ctx_(ctx),
        beams_(read_beams(ctx)),
        min_range_(ctx.number("min_range")),
        max_range_(ctx.number("max_range")),
        sigma_(ctx.number("noise_sigma")),
        dropout_(ctx.number("dropout")),
        normal_(static_cast<NormalChoice>(ctx.choice("normal"))),
        draws_(ctx.seed()),
        told_(beams_.size(), 0) {
    if (beams_.empty() || static_cast<int>(beams_.size()) > kMaxBeams)
      throw std::invalid_argument("proximity: parameter 'origins': expected 1 to " + std::to_string(kMaxBeams) +
                                  " beams, got " + std::to_string(beams_.size()));
    if (!(max_range_ > min_range_))
      throw std::invalid_argument("proximity: parameter 'max_range' (" + text(max_range_) +
                                  " m) must be greater than 'min_range' (" + text(min_range_) + " m)");
    if (normal_ == NormalChoice::Fit) check_fit_is_possible(beams_);
  }

  int dimension() const override { return static_cast<int>(beams_.size()); }
  std::string feature_name(int row) const override { return "d" + std::to_string(row); }

  void measure(const sdk::Request& request, sdk::SensorOutput& out) override {
    const Pose wMs = ctx_.frame_pose({}, request.at);
    const bool reading = !request.for_s_star;
    echoes_.clear();
    for (std::size_t i = 0; i < beams_.size(); ++i) {
      const int row = static_cast<int>(i);
      const Beam& b = beams_[i];
      // Drawn first, always both: the stream never depends on what is hit.
      const double drop = reading ? draws_.uniform() : 1.0;
      const double noise = reading ? sigma_ * draws_.gaussian() : 0.0;
      const std::optional<sdk::RayHit> hit = ctx_.cast_ray(wMs * b.o, wMs.linear() * b.u, max_range_);
      if (!hit) {
        no_echo(row, kMiss, "nothing within max_range " + text(max_range_) + " m", out);
        continue;
      }
      const double d_true = hit->distance;
      if (!(d_true > 0.0) || d_true < min_range_) {
        no_echo(row, kTooClose, "a surface at " + text(d_true) + " m, closer than min_range " + text(min_range_) + " m",
                out);
        continue;
      }
      const Vector3 n = (wMs.linear().transpose() * hit->normal).normalized();  // sensor frame
      if (grazing(b.u, n, d_true)) {
        no_echo(row, kGrazing, describe(RangefinderEcho::kGrazing), out);
        continue;
      }
      if (drop < dropout_) {  // a lost echo: no row, no message (it is the sensor's nature)
        out.set_valid(row, false);
        continue;
      }
      const double d = d_true + noise;
      out.s(row) = d;
      if (out.wants_L_true()) out.L_true().row(row) = beam_interaction(b.o, b.u, d_true, n);
      echoes_.push_back({row, d, n});
    }
    fill_L_hat(out);
  }

 private:
  struct Echo {
    int row;
    double d;   // measured
    Vector3 n;  // true normal at the hit, sensor frame
  };
  // Why a beam had no echo, each told once per beam (told_ holds the bits).
  enum : uint8_t { kMiss = 1, kTooClose = 2, kGrazing = 4 };

  void no_echo(int row, uint8_t why, const std::string& message, sdk::SensorOutput& out) {
    out.set_valid(row, false);
    uint8_t& told = told_[static_cast<std::size_t>(row)];
    if (told & why) return;
    told |= why;
    ctx_.log(sdk::LogLevel::Warning, "proximity '" + ctx_.instance_name() + "': beam " + std::to_string(row) +
                                         " (row d" + std::to_string(row) + ") has no echo: " + message);
  }

  void fill_L_hat(sdk::SensorOutput& out) const {
    if (normal_ != NormalChoice::Fit) {
      for (const Echo& e : echoes_) {
        const Beam& b = beams_[static_cast<std::size_t>(e.row)];
        out.L_hat.row(e.row) = beam_interaction(b.o, b.u, e.d, normal_ == NormalChoice::Hit ? e.n : Vector3(-b.u));
      }
      return;
    }
    if (echoes_.empty()) return;  // every row is invalid already
    std::vector<Vector3> points;
    for (const Echo& e : echoes_) {
      const Beam& b = beams_[static_cast<std::size_t>(e.row)];
      points.push_back(b.o + e.d * b.u);
    }
    const std::optional<Vector3> n = fit_normal(points);
    if (!n)
      throw sdk::Error(SERVOSIM_FEATURE_LOST,
                       "proximity '" + ctx_.instance_name() + "': normal: fit needs at least 3 echoes whose hit "
                       "points are not on one line, got " + std::to_string(echoes_.size()) +
                       (echoes_.size() >= 3 ? " on one line" : ""));
    for (const Echo& e : echoes_) {
      const Beam& b = beams_[static_cast<std::size_t>(e.row)];
      // The fitted plane must itself give this beam an echo, or (*) has no meaning (n . u -> 0).
      if (grazing(b.u, *n, e.d))
        throw sdk::Error(SERVOSIM_FEATURE_LOST, "proximity '" + ctx_.instance_name() + "': normal: fit: beam " +
                                                    std::to_string(e.row) + " grazes the fitted plane (" +
                                                    describe(RangefinderEcho::kGrazing) + ")");
      out.L_hat.row(e.row) = beam_interaction(b.o, b.u, e.d, *n);
    }
  }

  const sdk::Context& ctx_;
  std::vector<Beam> beams_;
  double min_range_, max_range_, sigma_, dropout_;
  NormalChoice normal_;
  Draws draws_;
  std::vector<uint8_t> told_;
  std::vector<Echo> echoes_;  // this measurement's, reused
};

}  // namespace
}  // namespace servosim::sensors

SERVOSIM_SENSOR_PLUGIN(
    servosim::sensors::Proximity, "proximity", "1.0",
    "Rangefinder beams: s = distances along each beam to the world (host ray cast), L of a plane of any "
    "orientation [6.103]-[6.106]",
    SERVOSIM_PARAM_NUMBER_LIST("origins", "[0, 0, 0]", "beam origins in the sensor frame, x y z per beam, m")
        .items(3, 3 * 64),
    SERVOSIM_PARAM_NUMBER_LIST("directions", "[0, 0, 1]",
                               "beam directions in the sensor frame, x y z per beam (normalized here)")
        .items(3, 3 * 64),
    SERVOSIM_PARAM_NUMBER("min_range", "0.0", "a hit closer than this has no echo, m").min(0.0),
    SERVOSIM_PARAM_NUMBER("max_range", "2.0", "nothing hit within this has no echo, m").above(0.0),
    SERVOSIM_PARAM_NUMBER("noise_sigma", "0.0", "standard deviation of the Gaussian noise on each distance, m")
        .min(0.0),
    SERVOSIM_PARAM_NUMBER("dropout", "0.0", "probability that a beam's echo is lost in a reading").min(0.0).below(1.0),
    SERVOSIM_PARAM_CHOICE("normal", "hit", "hit|fit|perpendicular",
                          "the surface normal in L_hat: the ray cast's (ideal), a plane fitted to the beams' hits "
                          "(>= 3, not on one line), or -u [6.103] (a model error on a tilted surface)"));
