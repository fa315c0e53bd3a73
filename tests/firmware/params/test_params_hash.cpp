// The configuration hash (betamu/params_hash.hpp): FNV-1a 64 against the
// published FNV test vectors, the canonical byte layout against bytes written
// out by hand, and the hash of a tiny input against a value computed
// independently (Python: FNV-1a 64 of b"vehicle.mass\0" + struct.pack("<f", 1400.0)).
#include <CppUTest/TestHarness.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "betamu/default_vehicle.hpp"
#include "betamu/params.hpp"
#include "betamu/params_hash.hpp"

using betamu::fnv1a64;
using betamu::kFnv1a64Offset;

// constexpr: the compiler computes the default vehicle's hash (the ECU's
// build checks its kBuildConfigHash the same way).
static_assert(betamu::config_hash(betamu::default_params()) == 0x549e5fa72a81c707ull,
              "the default vehicle's configuration hash (docs/configuration.md)");

TEST_GROUP(params_hash){};

TEST(params_hash, fnv1a64_matches_the_published_vectors) {
  const auto h = [](const char* s) {
    return fnv1a64(kFnv1a64Offset, reinterpret_cast<const std::uint8_t*>(s), std::strlen(s));
  };
  CHECK(h("") == 0xcbf29ce484222325ull);
  CHECK(h("a") == 0xaf63dc4c8601ec8cull);
  CHECK(h("foobar") == 0x85944171f73967e8ull);
}

TEST(params_hash, canonical_bytes_layout) {
  const betamu::Params p = betamu::default_params();
  const std::size_t n = betamu::canonical_param_bytes(p, nullptr, 0);
  std::vector<std::uint8_t> b(n);
  CHECK(betamu::canonical_param_bytes(p, b.data(), b.size()) == n);
  // First key: vehicle.mass = 1400.0f = 0x44AF0000, little-endian.
  const std::uint8_t head[] = {'v', 'e', 'h', 'i', 'c', 'l', 'e', '.', 'm', 'a', 's', 's', 0,
                               0x00, 0x00, 0xAF, 0x44};
  CHECK(n > sizeof head);
  MEMCMP_EQUAL(head, b.data(), sizeof head);
  // Last key: observer.mu_id_curve = arctan (the alias of tire.law), index 0 in {arctan, brush}.
  const char tail_key[] = "observer.mu_id_curve";
  const std::size_t tail_len = sizeof tail_key + 1u;  // key, NUL, one byte
  MEMCMP_EQUAL(tail_key, b.data() + n - tail_len, sizeof tail_key);
  BYTES_EQUAL(0u, b[n - 1]);
  // The hash of the default vehicle is FNV-1a 64 over exactly these bytes.
  CHECK(betamu::config_hash(p) == fnv1a64(kFnv1a64Offset, b.data(), b.size()));
}

TEST(params_hash, tiny_input_matches_an_independent_computation) {
  const std::uint8_t bytes[] = {'v', 'e', 'h', 'i', 'c', 'l', 'e', '.', 'm', 'a', 's', 's', 0,
                                0x00, 0x00, 0xAF, 0x44};
  CHECK(fnv1a64(kFnv1a64Offset, bytes, sizeof bytes) == 0x64c59ec6dc9df2deull);
}

TEST(params_hash, every_parameter_counts_and_the_name_does_not) {
  const betamu::Params p = betamu::default_params();
  const std::uint64_t h0 = betamu::config_hash(p);
  betamu::Params q = p;
  q.observer.pole2_per_s = -12.000001f;
  CHECK(betamu::config_hash(q) != h0);
  q = p;
  q.inputs.ground_speed = !q.inputs.ground_speed;
  CHECK(betamu::config_hash(q) != h0);
  q = p;
  q.observer.period_ms = 20u;
  CHECK(betamu::config_hash(q) != h0);
  q = p;
  q.observer.gain = betamu::GainStructure::Paper;
  CHECK(betamu::config_hash(q) != h0);
  q = p;
  q.name[0] = 'X';
  CHECK(betamu::config_hash(q) == h0);
}
