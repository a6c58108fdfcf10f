// Periodic features (an image line's theta, the orientation alpha of image
// moments): s reports the representative nearest s*, so s - s* has no jump.
#pragma once

#include <cmath>

namespace servosim::sensors {

constexpr double kPi = 3.14159265358979323846;

// The representative angle + k period in (ref - period/2, ref + period/2].
inline double near_angle(double angle, double ref, double period) {
  return angle - period * std::ceil((angle - ref - 0.5 * period) / period);
}

}  // namespace servosim::sensors
