#include "state/particles.hpp"

#include <algorithm>

namespace dustdem {

namespace {
// Copied back rather than swapped: each field keeps its own block, and with it the line within
// a page that the allocator gave it (util/staggered_allocator.hpp). A swap would hand every
// field, one re-sort after another, a block allocated at a different time, and the fields would
// drift onto the same lines.
template <class Array>
void apply_order(Array& v, const std::vector<std::int64_t>& order, Array& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  std::copy(scratch.begin(), scratch.end(), v.begin());
}
}  // namespace

void Particles::resize(std::size_t n) {
  for (const auto& f : kParticleFields) (this->*f.member).assign(n, 0.0);
  id.resize(n);
  for (std::size_t k = 0; k < n; ++k) id[k] = static_cast<std::int64_t>(k);
}

void Particles::permute(const std::vector<std::int64_t>& order) {
  DoubleArray scratch;
  for (const auto& f : kParticleFields) apply_order(this->*f.member, order, scratch);
  std::vector<std::int64_t> ids;
  apply_order(id, order, ids);
}

}  // namespace dustdem
