#pragma once
// Particle state as structure-of-arrays with a stable id (DESIGN example 3). Storage order
// changes at Morton re-sorts; `id` never does.
#include <cstdint>
#include <vector>

namespace dustdem {

struct Particles {
  std::vector<double> x, y, z;           // position [m], inside the box
  std::vector<double> vx, vy, vz;        // velocity [m/s] (box frame, PHYSICS §6)
  std::vector<double> wx, wy, wz;        // angular velocity [rad/s], lab frame
  std::vector<double> qw, qx, qy, qz;    // orientation quaternion, body -> lab
  std::vector<double> fx, fy, fz;        // force [N]
  std::vector<double> tx, ty, tz;        // torque [N m]
  std::vector<std::int64_t> id;          // stable id = row in the aggregate file

  std::size_t size() const { return id.size(); }
  void resize(std::size_t n);
  // new[k] = old[order[k]] for every array.
  void permute(const std::vector<std::int64_t>& order);
};

}  // namespace dustdem
