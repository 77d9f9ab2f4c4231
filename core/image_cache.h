#pragma once

#include <algorithm>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <utility>

#include "core/types.h"

namespace uwsfm {

// What the most recently used images hold (their features, their undistorted pixels, their
// depth maps), loaded on demand so that work over thousands of images never holds them all.
// Thread-safe: a value is loaded outside the lock (two threads may load the same one; one copy
// is kept) and shared while in use, also after it leaves the cache.
template <typename Value>
class ImageCache {
 public:
  using Loader = std::function<std::shared_ptr<const Value>(image_t)>;
  ImageCache(std::size_t capacity, Loader load) : capacity_(std::max<std::size_t>(1, capacity)), load_(std::move(load)) {}

  std::shared_ptr<const Value> Get(image_t image_id) {
    {
      std::lock_guard lock(mutex_);
      if (const auto found = entries_.find(image_id); found != entries_.end()) {
        order_.splice(order_.begin(), order_, found->second.second);
        return found->second.first;
      }
    }
    std::shared_ptr<const Value> value = load_(image_id);
    std::lock_guard lock(mutex_);
    if (const auto found = entries_.find(image_id); found != entries_.end()) return found->second.first;
    order_.push_front(image_id);
    entries_[image_id] = {value, order_.begin()};
    while (entries_.size() > capacity_) {
      entries_.erase(order_.back());
      order_.pop_back();
    }
    return value;
  }

 private:
  const std::size_t capacity_;
  const Loader load_;
  std::mutex mutex_;
  std::list<image_t> order_;  // most recent first
  std::unordered_map<image_t, std::pair<std::shared_ptr<const Value>, std::list<image_t>::iterator>> entries_;
};

}  // namespace uwsfm
