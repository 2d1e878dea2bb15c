// Basic numeric types shared by every stage. SI units throughout: metres, kilograms, seconds, radians.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

namespace polydem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

// Stable identity of a body for its whole life; array positions change when discharged bodies are
// compacted away, ids never do. Contact history is keyed by ids for that reason.
using BodyId = std::int64_t;

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace polydem
