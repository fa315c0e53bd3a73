// The configuration hash: FNV-1a 64 over the canonical parameter bytes
// (docs/configuration.md, "Configuration hash"). The same function gives the
// ECU's build-time value, betamu-linux's, betamu-replay's --summary-json and
// BETAMU_INFO's. Allocation-free, no heap; usable on the ECU.
//
// Canonical parameter bytes, version 1: for every key of the schema in
// params.hpp, in schema order (BETAMU_FLOAT_PARAMS, then BETAMU_UINT_PARAMS,
// BETAMU_BOOL_PARAMS, BETAMU_ENUM_PARAMS, each in its row order):
//   - the key "section.key" in ASCII, then one 0x00 byte;
//   - its value: a float as its IEEE-754 binary32 bit pattern, 4 bytes
//     little-endian; an unsigned integer as 4 bytes little-endian; a bool as
//     one byte 0x00 or 0x01; an enumeration as one byte, its index in the
//     key's list of names.
// vehicle.name is not part of it (a label: two files that differ only in
// their name configure the same estimator).
#pragma once

#include <cstddef>
#include <cstdint>

#include "betamu/params.hpp"

namespace betamu {

inline constexpr std::uint64_t kFnv1a64Offset = 0xcbf29ce484222325ull;  ///< FNV-1a 64 offset basis
inline constexpr std::uint64_t kFnv1a64Prime = 0x00000100000001b3ull;   ///< FNV 64 prime
/// Version of the canonical byte layout above (changes when the layout does,
/// not when a key is added: a new key changes the bytes by itself).
inline constexpr std::uint32_t kCanonicalParamsVersion = 1;

/// FNV-1a 64 of n bytes, continuing from h (kFnv1a64Offset to start).
constexpr std::uint64_t fnv1a64(std::uint64_t h, const std::uint8_t* bytes, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= bytes[i];
    h *= kFnv1a64Prime;
  }
  return h;
}

namespace detail {

// The canonical bytes go to sink(std::uint8_t), one byte at a time; every
// step is constexpr, so a configuration known at compile time (the ECU's
// kBuildParams) has its hash computed by the compiler.

template <class Sink>
constexpr void canonical_key(Sink& sink, const char* section, const char* key) {
  for (const char* c = section; *c != '\0'; ++c) sink(static_cast<std::uint8_t>(*c));
  sink(static_cast<std::uint8_t>('.'));
  for (const char* c = key; *c != '\0'; ++c) sink(static_cast<std::uint8_t>(*c));
  sink(std::uint8_t{0});
}

template <class Sink>
constexpr void canonical_u32(Sink& sink, std::uint32_t v) {
  for (std::uint32_t i = 0; i < 4u; ++i) sink(static_cast<std::uint8_t>((v >> (8u * i)) & 0xFFu));
}

template <class Sink>
constexpr void canonical_f32(Sink& sink, float v) {
  static_assert(sizeof(float) == 4, "binary32 float");
  canonical_u32(sink, __builtin_bit_cast(std::uint32_t, v));  // the IEEE-754 bit pattern
}

template <class Sink>
constexpr void canonical_u8(Sink& sink, std::uint8_t v) {
  sink(v);
}

/// FNV-1a 64 as a byte sink.
struct Fnv1a64Sink {
  std::uint64_t h = kFnv1a64Offset;
  constexpr void operator()(std::uint8_t b) {
    h ^= b;
    h *= kFnv1a64Prime;
  }
};

}  // namespace detail

/// Feeds the canonical bytes of p to sink(std::uint8_t), in order.
template <class Sink>
constexpr void canonical_param_bytes(const Params& p, Sink& sink) {
#define BETAMU_CANON_F(s, k, m, req, def, lo, lox, hi, hix, unit, doc) \
  detail::canonical_key(sink, #s, #k);                                 \
  detail::canonical_f32(sink, p.m);
#define BETAMU_CANON_U(s, k, m, req, def, lo, hi, unit, doc) \
  detail::canonical_key(sink, #s, #k);                       \
  detail::canonical_u32(sink, static_cast<std::uint32_t>(p.m));
#define BETAMU_CANON_B(s, k, m, req, def, doc) \
  detail::canonical_key(sink, #s, #k);         \
  detail::canonical_u8(sink, p.m ? std::uint8_t{1} : std::uint8_t{0});
#define BETAMU_CANON_E(s, k, m, def, names, doc) \
  detail::canonical_key(sink, #s, #k);           \
  detail::canonical_u8(sink, static_cast<std::uint8_t>(p.m));
  BETAMU_FLOAT_PARAMS(BETAMU_CANON_F)
  BETAMU_UINT_PARAMS(BETAMU_CANON_U)
  BETAMU_BOOL_PARAMS(BETAMU_CANON_B)
  BETAMU_ENUM_PARAMS(BETAMU_CANON_E)
#undef BETAMU_CANON_F
#undef BETAMU_CANON_U
#undef BETAMU_CANON_B
#undef BETAMU_CANON_E
}

/// Copies the canonical bytes of p into buf (at most cap bytes) and returns
/// their full length (larger than cap when buf was too small).
inline std::size_t canonical_param_bytes(const Params& p, std::uint8_t* buf, std::size_t cap) {
  std::size_t n = 0;
  auto sink = [&](std::uint8_t b) {
    if (buf != nullptr && n < cap) buf[n] = b;
    ++n;
  };
  canonical_param_bytes(p, sink);
  return n;
}

/// The configuration hash: FNV-1a 64 over the canonical bytes of p
/// (constexpr: the ECU's build checks its build-time value against it at
/// compile time).
constexpr std::uint64_t config_hash(const Params& p) {
  detail::Fnv1a64Sink sink;
  canonical_param_bytes(p, sink);
  return sink.h;
}

/// The name of the hash algorithm, as the summaries state it.
inline constexpr const char* kConfigHashAlgorithm = "FNV-1a-64";

}  // namespace betamu
