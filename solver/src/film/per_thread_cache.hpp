#pragma once
// Per-thread caches of the film solver: the march solves the same few
// patterns (one per step of the period and gear) thousands of times, so
// objects that depend on the pattern alone (factorisations with their
// ordering and symbolic analysis, temperature factors) are kept per thread,
// keyed by a hash.
#include <algorithm>
#include <bit>
#include <cstdint>
#include <memory>
#include <vector>

namespace egm::film {

// FNV-1a over 64-bit words (the per-thread caches' keys).
struct Fnv1a {
  std::uint64_t value = 1469598103934665603ull;
  void mix(std::uint64_t v) { value = (value ^ v) * 1099511628211ull; }
  void mix(double v) { mix(std::bit_cast<std::uint64_t>(v)); }
};

// A per-thread cache of up to 64 objects keyed by a hash, least recently used
// first out; a new key gets a default-constructed Made. One cache per
// <Stored, Made>.
template <class Stored, class Made = Stored>
std::shared_ptr<Stored> per_thread_cached(std::uint64_t key) {
  struct Entry { std::uint64_t key; std::shared_ptr<Stored> object; };
  thread_local std::vector<Entry> cache;
  for (std::size_t k = 0; k < cache.size(); ++k)
    if (cache[k].key == key) {
      auto s = cache[k].object;
      if (k + 1 != cache.size()) { std::rotate(cache.begin() + k, cache.begin() + k + 1, cache.end()); }
      return s;
    }
  std::shared_ptr<Stored> s = std::make_shared<Made>();
  if (cache.size() >= 64) cache.erase(cache.begin());  // least recently used
  cache.push_back({key, s});
  return s;
}

}  // namespace egm::film
