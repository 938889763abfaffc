// Values: a heterogeneous map from keys to manifold variables (GTSAM's Values, without Boost).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <memory>
#include <string>
#include <type_traits>
#include <typeinfo>
#include <vector>

#include <strata/core/errors.hpp>
#include <strata/core/key.hpp>
#include <strata/core/manifold.hpp>

namespace strata {

namespace detail {

/// Type-erased variable: the solver only needs its dimension and the ⊕ / ⊖ charts.
class ValueBase {
 public:
  virtual ~ValueBase() = default;
  virtual int dim() const = 0;
  virtual std::unique_ptr<ValueBase> clone() const = 0;
  /// this ← other when both hold the same type (returns false otherwise): copies without allocating.
  virtual bool assign(const ValueBase& other) = 0;
  /// this ← this ⊕ d, d of length dim().
  virtual void retractInPlace(const double* d) = 0;
  /// out ← other ⊖ this (other must hold the same type).
  virtual void local(const ValueBase& other, double* out) const = 0;
  virtual const std::type_info& type() const = 0;
  virtual std::string typeName() const = 0;
};

template <class T>
class ValueHolder final : public ValueBase {
 public:
  explicit ValueHolder(const T& v) : value(v) {}
  int dim() const override { return Manifold<T>::kDim; }
  std::unique_ptr<ValueBase> clone() const override { return std::make_unique<ValueHolder>(value); }
  bool assign(const ValueBase& other) override {
    if (other.type() != typeid(T)) return false;
    value = static_cast<const ValueHolder&>(other).value;
    return true;
  }
  void retractInPlace(const double* d) override {
    using Tangent = typename Manifold<T>::Tangent;
    value = Manifold<T>::retract(value, Eigen::Map<const Tangent>(d));
  }
  void local(const ValueBase& other, double* out) const override {
    using Tangent = typename Manifold<T>::Tangent;
    Eigen::Map<Tangent> dst(out);
    dst = Manifold<T>::local(value, static_cast<const ValueHolder&>(other).value);
  }
  const std::type_info& type() const override { return typeid(T); }
  std::string typeName() const override { return strata::typeName<T>(); }
  T value;
};

/// Eigen expressions (2.0 * v) are stored as their plain vector type.
template <class T, class = void>
struct Stored {
  using type = T;
};
template <class T>
struct Stored<T, std::enable_if_t<std::is_base_of_v<Eigen::MatrixBase<T>, T>>> {
  using type = typename T::PlainObject;
};
template <class T>
using StoredT = typename Stored<T>::type;

}  // namespace detail

class Values {
 public:
  Values() = default;
  Values(const Values& o) { *this = o; }
  Values(Values&&) noexcept = default;
  /// Deep copy. When both hold the same keys and types (an optimiser's trial point), the variables
  /// are copied in place, without one allocation per variable.
  Values& operator=(const Values& o) {
    if (this == &o) return *this;
    if (map_.size() == o.map_.size()) {
      std::size_t i = 0;
      for (; i < map_.size(); ++i)
        if (map_[i].first != o.map_[i].first || !map_[i].second->assign(*o.map_[i].second)) break;
      if (i == map_.size()) return *this;
    }
    map_.clear();
    map_.reserve(o.map_.size());
    for (const auto& [k, v] : o.map_) map_.emplace_back(k, v->clone());
    return *this;
  }
  Values& operator=(Values&&) noexcept = default;

  /// Adds a new variable; throws ValuesError if the key exists already.
  template <class T>
  void insert(Key k, const T& v) {
    slotForInsert(k) = std::make_unique<detail::ValueHolder<detail::StoredT<T>>>(v);
  }
  /// Changes an existing variable (same type); throws if it is missing.
  template <class T>
  void update(Key k, const T& v) {
    holder<detail::StoredT<T>>(k, "update").value = v;
  }
  /// Inserts or overwrites, whatever type was there.
  template <class T>
  void insertOrAssign(Key k, const T& v) {
    auto holder = std::make_unique<detail::ValueHolder<detail::StoredT<T>>>(v);
    if (auto* slot = find(k)) *slot = std::move(holder);
    else slotForInsert(k) = std::move(holder);
  }
  /// Adds every variable of `other`; throws on a key present in both.
  void insert(const Values& other);

  template <class T>
  const T& at(Key k) const {
    return const_cast<Values*>(this)->holder<T>(k, "at").value;
  }

  bool exists(Key k) const { return const_cast<Values*>(this)->find(k) != nullptr; }
  void erase(Key k);
  std::size_t size() const { return map_.size(); }
  bool empty() const { return map_.empty(); }
  int dim(Key k) const { return base(k).dim(); }
  /// Sum of the dimensions of all variables.
  int totalDim() const;
  std::vector<Key> keys() const;
  std::string typeNameOf(Key k) const { return base(k).typeName(); }

  /// The type-erased variable under k, for solvers that keep a pointer per variable: it stays
  /// valid while k is in this Values (inserting or erasing other keys does not move it).
  detail::ValueBase& variable(Key k) { return mutableBase(k); }

  /// x_k ← x_k ⊕ d (d of length dim(k)).
  void retractInPlace(Key k, const double* d) { mutableBase(k).retractInPlace(d); }
  /// other_k ⊖ this_k into out (length dim(k)).
  void local(Key k, const Values& other, double* out) const;

  // Iteration in key order, for tools that walk every variable. Storage is a vector sorted by key
  // (a flat map): lookups by binary search stay in cache, and keys arrive mostly in order.
  using Map = std::vector<std::pair<Key, std::unique_ptr<detail::ValueBase>>>;
  Map::const_iterator begin() const { return map_.begin(); }
  Map::const_iterator end() const { return map_.end(); }

 private:
  const detail::ValueBase& base(Key k) const;
  std::unique_ptr<detail::ValueBase>* find(Key k);
  /// A new empty slot at k's sorted position; throws if k exists.
  std::unique_ptr<detail::ValueBase>& slotForInsert(Key k);
  detail::ValueBase& mutableBase(Key k) { return const_cast<detail::ValueBase&>(base(k)); }
  [[noreturn]] void throwWrongType(Key k, const std::string& wanted, const char* op) const;

  template <class T>
  detail::ValueHolder<T>& holder(Key k, const char* op) {
    detail::ValueBase& b = mutableBase(k);
    if (b.type() != typeid(T)) throwWrongType(k, strata::typeName<T>(), op);
    return static_cast<detail::ValueHolder<T>&>(b);
  }

  Map map_;
};

}  // namespace strata
