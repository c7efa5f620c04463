#include "state/particles.hpp"

namespace dustdem {

namespace {
template <class Array>
void apply_order(Array& v, const std::vector<std::int64_t>& order, Array& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}
}  // namespace

void Particles::resize(std::size_t n) {
  for (const auto& f : kParticleFields) (this->*f.member).assign(n, 0.0);
  qw.assign(n, 1.0);  // the identity rotation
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
