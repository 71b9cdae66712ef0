// A map that remembers at most `capacity` keys: touching a key makes it the newest, inserting one
// beyond the capacity forgets the oldest (handed to an optional callback and counted). For
// everything a peer can make compassd remember (client ids, other daemons' device names, reply
// instances): a peer inventing keys only pushes out old entries, it cannot grow memory.
#pragma once

#include <cstdint>
#include <functional>
#include <list>
#include <unordered_map>
#include <utility>

namespace compass::service {

template <class K, class V>
class BoundedMap {
 public:
  using Evicted = std::function<void(const K&, V&)>;

  explicit BoundedMap(std::size_t capacity, Evicted on_evict = {})
      : capacity_(capacity == 0 ? 1 : capacity), on_evict_(std::move(on_evict)) {}

  // The entry for key, created (value-initialised) when new; either way it becomes the newest.
  V& touch(const K& key, bool* inserted = nullptr) {
    if (auto it = index_.find(key); it != index_.end()) {
      order_.splice(order_.begin(), order_, it->second);
      if (inserted) *inserted = false;
      return it->second->second;
    }
    if (inserted) *inserted = true;
    order_.emplace_front(key, V{});
    index_.emplace(key, order_.begin());
    while (order_.size() > capacity_) {
      auto& oldest = order_.back();
      if (on_evict_) on_evict_(oldest.first, oldest.second);
      index_.erase(oldest.first);
      order_.pop_back();
      ++evicted_;
    }
    return order_.front().second;
  }

  // The entry for key without changing its age; nullptr when unknown.
  V* find(const K& key) {
    auto it = index_.find(key);
    return it == index_.end() ? nullptr : &it->second->second;
  }
  const V* find(const K& key) const {
    auto it = index_.find(key);
    return it == index_.end() ? nullptr : &it->second->second;
  }

  void erase(const K& key) {
    if (auto it = index_.find(key); it != index_.end()) {
      order_.erase(it->second);
      index_.erase(it);
    }
  }
  void clear() {
    order_.clear();
    index_.clear();
  }

  template <class F>
  void for_each(F&& f) const {
    for (const auto& [k, v] : order_) f(k, v);
  }

  std::size_t size() const { return order_.size(); }
  std::size_t capacity() const { return capacity_; }
  std::uint64_t evicted() const { return evicted_; }  // entries forgotten because of the capacity

 private:
  std::size_t capacity_;
  Evicted on_evict_;
  std::list<std::pair<K, V>> order_;  // newest first
  std::unordered_map<K, typename std::list<std::pair<K, V>>::iterator> index_;
  std::uint64_t evicted_ = 0;
};

}  // namespace compass::service
