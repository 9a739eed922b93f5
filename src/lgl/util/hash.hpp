// FNV-1a (64 bit): a cheap checksum of bytes, to notice damaged or edited files (not a cryptographic hash).
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace lgl {

inline constexpr std::uint64_t kFnv1aBasis = 1469598103934665603ULL;

/// Continues the FNV-1a hash `h` over `bytes`; start with kFnv1aBasis.
inline std::uint64_t fnv1a(std::span<const unsigned char> bytes, std::uint64_t h = kFnv1aBasis) {
  for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ULL;
  return h;
}

inline std::uint64_t fnv1a(std::string_view text, std::uint64_t h = kFnv1aBasis) {
  return fnv1a({reinterpret_cast<const unsigned char*>(text.data()), text.size()}, h);
}

}  // namespace lgl
