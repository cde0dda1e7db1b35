#pragma once
// Fixed-capacity Eigen types: sized at run time up to kMaxSensors, stored inline, so that no
// FDI computation ever touches the heap.

#include <Eigen/Core>

#include "fdi/sensor_set.hpp"

namespace rimu::fdi {

using SensorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxSensors, 1>;
using AxisMatrix = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::ColMajor, kMaxSensors, 3>;
using ParityVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxSensors - 3, 1>;
using ParityMatrixStorage =
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, kMaxSensors - 3, kMaxSensors>;

}  // namespace rimu::fdi
