#include "analysis/gyration.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>

#include "analysis/fabric.hpp"

namespace dustdem::analysis {

Unwrapped unwrap_along_contacts(const std::vector<double>& position, const std::vector<std::int64_t>& id,
                                const std::vector<std::int64_t>& pairs, double L) {
  const std::size_t n = id.size();
  const IdIndex index(id);
  auto stored = [&](std::size_t r) { return Eigen::Vector3d(position[3 * r], position[3 * r + 1], position[3 * r + 2]); };
  // Neighbour rows of each row, in ascending id order (the walk must not depend on the order
  // in which the engine happened to store particles and contacts).
  std::vector<std::vector<std::size_t>> neighbours(n);
  for (std::size_t k = 0; k + 1 < pairs.size(); k += 2) {
    const std::size_t a = index.row(pairs[k]), b = index.row(pairs[k + 1]);
    neighbours[a].push_back(b);
    neighbours[b].push_back(a);
  }
  for (auto& nb : neighbours) std::sort(nb.begin(), nb.end(), [&](std::size_t p, std::size_t q) { return id[p] < id[q]; });
  std::vector<std::size_t> by_id(n);
  std::iota(by_id.begin(), by_id.end(), std::size_t{0});
  std::sort(by_id.begin(), by_id.end(), [&](std::size_t p, std::size_t q) { return id[p] < id[q]; });

  Unwrapped u;
  u.position.resize(n);
  std::vector<bool> reached(n, false);
  for (const std::size_t root : by_id) {
    if (reached[root]) continue;
    ++u.clusters;
    reached[root] = true;
    u.position[root] = stored(root);
    std::deque<std::size_t> queue{root};
    while (!queue.empty()) {
      const std::size_t a = queue.front();
      queue.pop_front();
      for (const std::size_t b : neighbours[a]) {
        if (reached[b]) continue;
        reached[b] = true;
        u.position[b] = u.position[a] + minimum_image(stored(b) - stored(a), L);
        queue.push_back(b);
      }
    }
  }
  // A contact whose unwrapped vector is not its minimum-image vector closes a loop around the
  // box (the difference is a lattice vector, so half a box edge separates the two cases).
  for (std::size_t k = 0; k + 1 < pairs.size(); k += 2) {
    const std::size_t a = index.row(pairs[k]), b = index.row(pairs[k + 1]);
    const Eigen::Vector3d gap = (u.position[b] - u.position[a]) - minimum_image(stored(b) - stored(a), L);
    if (gap.cwiseAbs().maxCoeff() > 0.5 * L) ++u.winding_contacts;
  }
  return u;
}

Gyration gyration_tensor(const std::vector<Eigen::Vector3d>& position) {
  Gyration g;
  if (position.empty()) return g;
  const double n = static_cast<double>(position.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& r : position) mean += r;
  mean /= n;
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();  // two passes: no cancellation of |r̄|² against ⟨|r|²⟩
  for (const auto& r : position) S += (r - mean) * (r - mean).transpose();
  S /= n;
  g.principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S, Eigen::EigenvaluesOnly).eigenvalues();
  const double rg2 = g.principal.sum();
  g.Rg = std::sqrt(std::max(rg2, 0.0));
  g.asphericity = g.principal[2] - 0.5 * (g.principal[0] + g.principal[1]);
  g.relative_asphericity = rg2 > 0 ? g.asphericity / rg2 : 0.0;
  return g;
}

}  // namespace dustdem::analysis
