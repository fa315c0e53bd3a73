// Wake-up latency statistics of betamu-linux's real-time loop. No heap.
#pragma once

#include <cstdint>

namespace betamu::linuxfw {

/// Wake-up latency histogram (1 us bins up to kBins - 1 us, one overflow bin)
/// for median / p99 / max without allocation.
class LatencyHistogram {
 public:
  static constexpr std::uint32_t kBins = 20001;  ///< 0..20000 us; the last bin is ">= 20 ms"
  void add(std::uint64_t latency_us) {
    const std::uint64_t b = latency_us < kBins - 1 ? latency_us : kBins - 1;
    ++bins_[b];
    ++count_;
    if (latency_us > max_us_) max_us_ = latency_us;
  }
  std::uint64_t count() const { return count_; }
  std::uint64_t max_us() const { return max_us_; }
  /// Smallest latency L (us) with at least permille/1000 of the samples <= L
  /// (500: median, 990: p99); 0 when empty.
  std::uint64_t quantile_us(std::uint32_t permille) const {
    if (count_ == 0) return 0;
    std::uint64_t need = (static_cast<std::uint64_t>(permille) * count_ + 999u) / 1000u;
    if (need < 1) need = 1;
    std::uint64_t seen = 0;
    for (std::uint32_t b = 0; b < kBins; ++b) {
      seen += bins_[b];
      if (seen >= need) return b == kBins - 1 ? max_us_ : b;
    }
    return max_us_;
  }

 private:
  std::uint32_t bins_[kBins] = {};
  std::uint64_t count_ = 0;
  std::uint64_t max_us_ = 0;
};

}  // namespace betamu::linuxfw
