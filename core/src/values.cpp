#include <cxxabi.h>

#include <cstdlib>
#include <strata/core/values.hpp>

namespace strata {

namespace detail {
std::string demangle(const char* mangled) {
  int status = 0;
  char* d = abi::__cxa_demangle(mangled, nullptr, nullptr, &status);
  std::string out = (status == 0 && d) ? d : mangled;
  std::free(d);
  // Messages read better without our own namespace: "SE3", not "strata::SE3".
  for (std::size_t pos; (pos = out.find("strata::")) != std::string::npos;) out.erase(pos, 8);
  return out;
}
}  // namespace detail

void Values::insert(const Values& other) {
  for (const auto& [k, v] : other.map_) slotForInsert(k) = v->clone();
}

std::unique_ptr<detail::ValueBase>* Values::find(Key k) {
  auto it =
      std::lower_bound(map_.begin(), map_.end(), k, [](const auto& e, Key key) { return e.first < key; });
  return (it != map_.end() && it->first == k) ? &it->second : nullptr;
}

std::unique_ptr<detail::ValueBase>& Values::slotForInsert(Key k) {
  auto it =
      std::lower_bound(map_.begin(), map_.end(), k, [](const auto& e, Key key) { return e.first < key; });
  if (it != map_.end() && it->first == k)
    throw ValuesError("Values::insert: variable " + keyName(k) + " exists already");
  return map_.emplace(it, k, nullptr)->second;
}

void Values::erase(Key k) {
  auto it =
      std::lower_bound(map_.begin(), map_.end(), k, [](const auto& e, Key key) { return e.first < key; });
  if (it == map_.end() || it->first != k) throw ValuesError("Values::erase: no variable " + keyName(k));
  map_.erase(it);
}

int Values::totalDim() const {
  int d = 0;
  for (const auto& kv : map_) d += kv.second->dim();
  return d;
}

std::vector<Key> Values::keys() const {
  std::vector<Key> out;
  out.reserve(map_.size());
  for (const auto& kv : map_) out.push_back(kv.first);
  return out;
}

void Values::local(Key k, const Values& other, double* out) const {
  const detail::ValueBase& a = base(k);
  const detail::ValueBase& b = other.base(k);
  if (a.type() != b.type()) throwWrongType(k, a.typeName(), "local");
  a.local(b, out);
}

const detail::ValueBase& Values::base(Key k) const {
  auto* slot = const_cast<Values*>(this)->find(k);
  if (!slot) throw ValuesError("Values: no variable " + keyName(k));
  return **slot;
}

void Values::throwWrongType(Key k, const std::string& wanted, const char* op) const {
  throw ValuesError("Values::" + std::string(op) + ": variable " + keyName(k) + " holds " +
                    base(k).typeName() + ", not " + wanted);
}

}  // namespace strata
