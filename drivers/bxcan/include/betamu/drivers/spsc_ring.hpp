// Lock-free single-producer single-consumer ring of fixed capacity (a power
// of two), for the CAN receive interrupt (producer) and the control task
// (consumer). No heap, no locks, no interrupt masking: each index is written
// by one side only; the producer publishes a slot with a release store of
// head, the consumer frees it with a release store of tail (on the
// Cortex-M4, plain 32-bit loads and stores with DMB barriers).
#pragma once

#include <atomic>
#include <cstdint>

namespace betamu::drivers {

template <class T, std::uint32_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2u && (Capacity & (Capacity - 1u)) == 0u,
                "capacity must be a power of two");
  static_assert(std::atomic<std::uint32_t>::is_always_lock_free);

 public:
  /// Producer side. False (and nothing stored) when full.
  bool push(const T& v) {
    const std::uint32_t head = head_.load(std::memory_order_relaxed);
    const std::uint32_t tail = tail_.load(std::memory_order_acquire);
    if (head - tail >= Capacity) return false;
    slots_[head & (Capacity - 1u)] = v;
    head_.store(head + 1u, std::memory_order_release);
    return true;
  }

  /// Consumer side. False (out unchanged) when empty.
  bool pop(T& out) {
    const std::uint32_t tail = tail_.load(std::memory_order_relaxed);
    const std::uint32_t head = head_.load(std::memory_order_acquire);
    if (head == tail) return false;
    out = slots_[tail & (Capacity - 1u)];
    tail_.store(tail + 1u, std::memory_order_release);
    return true;
  }

  /// Entries waiting (exact for either side's own view).
  std::uint32_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr std::uint32_t capacity() { return Capacity; }

  /// Empties the ring. Only while neither side runs (open/close).
  void clear() {
    head_.store(0u, std::memory_order_relaxed);
    tail_.store(0u, std::memory_order_relaxed);
  }

 private:
  T slots_[Capacity] = {};
  std::atomic<std::uint32_t> head_{0u};  ///< written by the producer only
  std::atomic<std::uint32_t> tail_{0u};  ///< written by the consumer only
};

}  // namespace betamu::drivers
