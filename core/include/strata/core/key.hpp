// Typed variable keys: a character symbol in the top byte and an index below (GTSAM's Symbol), so
// that every message can name a variable the way the user wrote it: x12, v3, l305.
#pragma once

#include <cstdint>
#include <string>

namespace strata {

using Key = std::uint64_t;

constexpr int kKeyIndexBits = 56;
constexpr Key kKeyIndexMask = (Key(1) << kKeyIndexBits) - 1;

constexpr Key symbol(char c, std::uint64_t index) {
  return (Key(static_cast<unsigned char>(c)) << kKeyIndexBits) | (index & kKeyIndexMask);
}
constexpr char keySymbol(Key k) { return static_cast<char>(k >> kKeyIndexBits); }
constexpr std::uint64_t keyIndex(Key k) { return k & kKeyIndexMask; }

/// "x12" for X(12); a key without a printable symbol prints as its number.
inline std::string keyName(Key k) {
  const char c = keySymbol(k);
  if (c >= 'a' && c <= 'z') return std::string(1, c) + std::to_string(keyIndex(k));
  if (c >= 'A' && c <= 'Z') return std::string(1, static_cast<char>(c - 'A' + 'a')) + std::to_string(keyIndex(k));
  return std::to_string(k);
}

/// Shorthands of CONVENTIONS.md: pose, velocity, IMU bias, landmark, inverse depth, extrinsic.
inline namespace symbols {
constexpr Key X(std::uint64_t i) { return symbol('x', i); }
constexpr Key V(std::uint64_t i) { return symbol('v', i); }
constexpr Key B(std::uint64_t i) { return symbol('b', i); }
constexpr Key L(std::uint64_t i) { return symbol('l', i); }
constexpr Key D(std::uint64_t i) { return symbol('d', i); }
constexpr Key E(std::uint64_t i) { return symbol('e', i); }
}  // namespace symbols

}  // namespace strata
