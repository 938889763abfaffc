#include <algorithm>
#include <strata/core/factor_graph.hpp>

namespace strata {

std::string Factor::describe() const {
  std::string s = name() + "(";
  for (std::size_t i = 0; i < keys_.size(); ++i) s += (i ? ", " : "") + keyName(keys_[i]);
  return s + ")";
}

std::vector<Key> FactorGraph::keys() const {
  std::vector<Key> ks;
  for (const auto& f : factors_) ks.insert(ks.end(), f->keys().begin(), f->keys().end());
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  return ks;
}

}  // namespace strata
