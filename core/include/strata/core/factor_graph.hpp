// FactorGraph: an ordered list of factors (GTSAM's NonlinearFactorGraph).
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include <strata/core/factor.hpp>

namespace strata {

class FactorGraph {
 public:
  void add(FactorPtr f) { factors_.push_back(std::move(f)); }
  template <class F, class... Args>
  std::shared_ptr<F> emplace(Args&&... args) {
    auto f = std::make_shared<F>(std::forward<Args>(args)...);
    factors_.push_back(f);
    return f;
  }
  void add(const FactorGraph& other) { factors_.insert(factors_.end(), other.factors_.begin(), other.factors_.end()); }

  std::size_t size() const { return factors_.size(); }
  bool empty() const { return factors_.empty(); }
  const FactorPtr& operator[](std::size_t i) const { return factors_[i]; }
  std::vector<FactorPtr>::const_iterator begin() const { return factors_.begin(); }
  std::vector<FactorPtr>::const_iterator end() const { return factors_.end(); }

  /// Σ ½ρ(‖r‖²) at `values`.
  double error(const Values& values) const {
    double e = 0.0;
    for (const auto& f : factors_) e += f->error(values);
    return e;
  }
  /// Sorted, unique keys that some factor touches.
  std::vector<Key> keys() const;

 private:
  std::vector<FactorPtr> factors_;
};

}  // namespace strata
