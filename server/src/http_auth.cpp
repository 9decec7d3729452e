#include <openssl/crypto.h>
#include <openssl/evp.h>

#include <iterator>

#include "http_internal.h"

namespace gs::server::httpd {

bool tokenMatches(const std::string& given, const std::string& token) {
  unsigned char a[EVP_MAX_MD_SIZE], b[EVP_MAX_MD_SIZE];
  unsigned int na = 0, nb = 0;
  if (EVP_Digest(given.data(), given.size(), a, &na, EVP_sha256(), nullptr) != 1 ||
      EVP_Digest(token.data(), token.size(), b, &nb, EVP_sha256(), nullptr) != 1 || na != nb) {
    return false;
  }
  return CRYPTO_memcmp(a, b, na) == 0;
}

int AuthThrottle::blockedFor(const std::string& addr) {
  std::lock_guard lock(mutex_);
  auto it = entries_.find(addr);
  if (it == entries_.end()) return 0;
  const auto now = Clock::now();
  if (now >= it->second.window_end) {
    entries_.erase(it);
    return 0;
  }
  if (it->second.failures < limit_) return 0;
  return 1 +
         static_cast<int>(
             std::chrono::duration_cast<std::chrono::seconds>(it->second.window_end - now).count());
}

void AuthThrottle::failed(const std::string& addr) {
  std::lock_guard lock(mutex_);
  const auto now = Clock::now();
  if (entries_.size() >= kMaxEntries && !entries_.count(addr)) prune(now);
  auto& e = entries_[addr];
  if (e.failures == 0 || now >= e.window_end) {
    e.failures = 0;
    e.window_end = now + window_;
  }
  ++e.failures;
}

void AuthThrottle::prune(Clock::time_point now) {
  for (auto it = entries_.begin(); it != entries_.end();) {
    it = now >= it->second.window_end ? entries_.erase(it) : std::next(it);
  }
  while (entries_.size() >= kMaxEntries) {
    auto oldest = entries_.begin();
    for (auto it = entries_.begin(); it != entries_.end(); ++it) {
      if (it->second.window_end < oldest->second.window_end) oldest = it;
    }
    entries_.erase(oldest);
  }
}

}  // namespace gs::server::httpd
