#include "analysis/fabric.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace dustdem::analysis {

Eigen::Vector3d minimum_image(const Eigen::Vector3d& d, double L) {
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) out[c] = d[c] - L * std::nearbyint(d[c] / L);
  return out;
}

IdIndex::IdIndex(const std::vector<std::int64_t>& id) {
  for (std::size_t r = 0; r < id.size(); ++r)
    if (!rows_.emplace(id[r], r).second) throw std::invalid_argument("particle id " + std::to_string(id[r]) + " appears twice");
}

std::size_t IdIndex::row(std::int64_t id) const {
  const auto it = rows_.find(id);
  if (it == rows_.end()) throw std::invalid_argument("contact names particle id " + std::to_string(id) + ", which is not in the snapshot");
  return it->second;
}

std::vector<Eigen::Vector3d> contact_normals(const std::vector<double>& position, const std::vector<std::int64_t>& id,
                                             const std::vector<std::int64_t>& pairs, double L) {
  const IdIndex index(id);
  auto at = [&](std::size_t r) { return Eigen::Vector3d(position[3 * r], position[3 * r + 1], position[3 * r + 2]); };
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(pairs.size() / 2);
  for (std::size_t k = 0; k + 1 < pairs.size(); k += 2) {
    const Eigen::Vector3d d = minimum_image(at(index.row(pairs[k + 1])) - at(index.row(pairs[k])), L);
    const double len = d.norm();
    if (!(len > 0))
      throw std::invalid_argument("contact " + std::to_string(pairs[k]) + "-" + std::to_string(pairs[k + 1]) + " joins coincident centres");
    normals.push_back(d / len);
  }
  return normals;
}

double deviatoric_anisotropy(const Eigen::Matrix3d& T) {
  const double tr = T.trace();
  if (tr == 0) return std::numeric_limits<double>::quiet_NaN();
  const Eigen::Matrix3d dev = T / tr - Eigen::Matrix3d::Identity() / 3.0;
  return std::sqrt(1.5 * dev.cwiseProduct(dev).sum());  // dev:dev = Σ_ij dev_ij²
}

Fabric fabric_tensor(const std::vector<Eigen::Vector3d>& normals, const std::vector<double>& weights) {
  if (!weights.empty() && weights.size() != normals.size())
    throw std::invalid_argument("fabric_tensor: " + std::to_string(weights.size()) + " weights for " + std::to_string(normals.size()) +
                                " normals");
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  double total = 0;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    sum += w * normals[k] * normals[k].transpose();
    total += w;
  }
  Fabric f;
  if (total == 0) return f;
  f.tensor = sum / total;
  f.eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(f.tensor, Eigen::EigenvaluesOnly).eigenvalues();
  f.anisotropy = deviatoric_anisotropy(f.tensor);
  return f;
}

}  // namespace dustdem::analysis
