// SPDX-License-Identifier: GPL-3.0-or-later
#ifndef SML_INTERNAL_OBJECT_POOL_H
#define SML_INTERNAL_OBJECT_POOL_H

/// \file object_pool.h
/// Large working objects (a per-face slot map, the rasterizer's arrays) kept
/// for reuse by whichever task needs one next, so that each is allocated once
/// per task in flight rather than once per view. A thread's own object would
/// not do: a thread waiting inside one view's parallel loop may start another.

#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace sml {
namespace internal {

template <typename T>
class Object_pool
{
public:
  /// A free object, or `make()` when there is none.
  template <typename Make>
  std::unique_ptr<T> take(Make&& make)
  {
    {
      std::lock_guard<std::mutex> lock(m_mutex);
      if (!m_free.empty()) {
        std::unique_ptr<T> object = std::move(m_free.back());
        m_free.pop_back();
        return object;
      }
    }
    return make();
  }

  void give(std::unique_ptr<T> object)
  {
    std::lock_guard<std::mutex> lock(m_mutex);
    m_free.push_back(std::move(object));
  }

private:
  std::mutex m_mutex;
  std::vector<std::unique_ptr<T>> m_free;
};

} // namespace internal
} // namespace sml

#endif // SML_INTERNAL_OBJECT_POOL_H
