// FNV-1a 64-bit, used for layer checksums and the serialization trailer.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace gs::mapping {

class Fnv1a {
 public:
  void addBytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h_ ^= p[i];
      h_ *= 1099511628211ULL;
    }
  }
  template <typename T>
  void add(const T& v) {
    addBytes(&v, sizeof(T));
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_ = 1469598103934665603ULL;
};

}  // namespace gs::mapping
