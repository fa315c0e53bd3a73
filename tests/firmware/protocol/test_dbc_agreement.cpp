// The codec and config/can/betamu.dbc agree, signal for signal: every signal
// the codec packs appears in the DBC and every DBC signal is covered; for
// each, values packed by the codec are extracted by a generic DBC-driven bit
// extractor written here (start bit, length, byte order, sign, factor) and
// raw values inserted by the DBC description are unpacked by the codec; no
// bit the codec writes is left undescribed by the DBC. The DBC and the code
// cannot drift apart silently. The frame table (frame_table.hpp) is checked
// against the DBC too: every row's id, name, DLC and cycle time
// (GenMsgCycleTime) are the DBC's, and every DBC message is a row.
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "betamu/canlog/dbc.hpp"
#include "betamu/protocol/can_matrix.hpp"
#include "betamu/protocol/frame_table.hpp"

#include <CppUTest/TestHarness.h>

using namespace betamu::protocol;
using betamu::canlog::Dbc;
using betamu::canlog::DbcMessage;
using betamu::canlog::DbcSignal;

namespace {

// ---------------------------------------------------------------- the DBC side

// Bit positions of a signal, least significant raw bit first, as frame bit
// numbers (byte * 8 + bit-in-byte).
std::vector<std::uint32_t> signal_bits(const DbcSignal& s) {
  std::vector<std::uint32_t> bits;
  if (s.little_endian) {
    for (std::uint32_t i = 0; i < s.length; ++i) bits.push_back(s.start_bit + i);
  } else {
    // Motorola: start bit is the MSB; walk towards the LSB in DBC's sawtooth order.
    std::vector<std::uint32_t> msb_first;
    std::uint32_t pos = s.start_bit;
    for (std::uint32_t i = 0; i < s.length; ++i) {
      msb_first.push_back(pos);
      pos = (pos % 8u == 0u) ? pos + 15u : pos - 1u;
    }
    bits.assign(msb_first.rbegin(), msb_first.rend());
  }
  return bits;
}

std::int64_t extract_raw(const CanFrame& f, const DbcSignal& s) {
  std::uint64_t u = 0;
  const std::vector<std::uint32_t> bits = signal_bits(s);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    const std::uint32_t b = bits[i];
    if ((f.data[b / 8u] >> (b % 8u)) & 1u) u |= (std::uint64_t{1} << i);
  }
  if (s.is_signed && s.length < 64 && (u >> (s.length - 1u)) & 1u) {
    u |= ~((std::uint64_t{1} << s.length) - 1u);  // sign extension
  }
  return static_cast<std::int64_t>(u);
}

void insert_raw(CanFrame& f, const DbcSignal& s, std::int64_t raw) {
  const auto u = static_cast<std::uint64_t>(raw);
  const std::vector<std::uint32_t> bits = signal_bits(s);
  for (std::size_t i = 0; i < bits.size(); ++i) {
    const std::uint32_t b = bits[i];
    const auto mask = static_cast<std::uint8_t>(1u << (b % 8u));
    if ((u >> i) & 1u) {
      f.data[b / 8u] = static_cast<std::uint8_t>(f.data[b / 8u] | mask);
    } else {
      f.data[b / 8u] = static_cast<std::uint8_t>(f.data[b / 8u] & ~mask);
    }
  }
}

std::int64_t raw_min(const DbcSignal& s) {
  return s.is_signed ? -(std::int64_t{1} << (s.length - 1u)) : 0;
}
std::int64_t raw_max(const DbcSignal& s) {
  return s.is_signed ? (std::int64_t{1} << (s.length - 1u)) - 1
                     : static_cast<std::int64_t>((std::uint64_t{1} << s.length) - 1u);
}

// ---------------------------------------------------------------- the codec side

// One frame of the codec, seen as named values: physical values for scaled
// signals, 0/1 for status bits, integers for FaultCode and the info fields.
struct CodecMessage {
  std::uint32_t id;
  const char* name;
  std::vector<std::string> signals;
  std::function<void(const std::map<std::string, double>&, std::uint8_t, CanFrame&)> pack;
  std::function<bool(const CanFrame&, std::map<std::string, double>&)> unpack;
};

float f32(const std::map<std::string, double>& v, const std::string& k) {
  const auto it = v.find(k);
  return it == v.end() ? 0.0f : static_cast<float>(it->second);
}
bool flag(const std::map<std::string, double>& v, const std::string& k) {
  const auto it = v.find(k);
  return it != v.end() && it->second != 0.0;
}
double b2d(bool b) { return b ? 1.0 : 0.0; }

std::vector<CodecMessage> codec_messages() {
  std::vector<CodecMessage> c;
  c.push_back({kIdImu, "IMU",
               {"YawRate", "LatAccel", "LongAccel", "YawRateValid", "LatAccelValid",
                "LongAccelValid"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 ImuSignals s;
                 s.yaw_rate_radps = f32(v, "YawRate");
                 s.lat_accel_mps2 = f32(v, "LatAccel");
                 s.long_accel_mps2 = f32(v, "LongAccel");
                 s.yaw_rate_valid = flag(v, "YawRateValid");
                 s.lat_accel_valid = flag(v, "LatAccelValid");
                 s.long_accel_valid = flag(v, "LongAccelValid");
                 pack_imu(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 ImuSignals s;
                 if (!unpack_imu(f, s)) return false;
                 v["YawRate"] = s.yaw_rate_radps;
                 v["LatAccel"] = s.lat_accel_mps2;
                 v["LongAccel"] = s.long_accel_mps2;
                 v["YawRateValid"] = b2d(s.yaw_rate_valid);
                 v["LatAccelValid"] = b2d(s.lat_accel_valid);
                 v["LongAccelValid"] = b2d(s.long_accel_valid);
                 return true;
               }});
  c.push_back({kIdSteering, "STEERING",
               {"SteeringWheelAngle", "SteeringWheelRate", "SteeringAngleValid"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 SteeringSignals s;
                 s.angle_rad = f32(v, "SteeringWheelAngle");
                 s.rate_radps = f32(v, "SteeringWheelRate");
                 s.angle_valid = flag(v, "SteeringAngleValid");
                 pack_steering(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 SteeringSignals s;
                 if (!unpack_steering(f, s)) return false;
                 v["SteeringWheelAngle"] = s.angle_rad;
                 v["SteeringWheelRate"] = s.rate_radps;
                 v["SteeringAngleValid"] = b2d(s.angle_valid);
                 return true;
               }});
  for (int rear = 0; rear < 2; ++rear) {
    const std::string l = rear ? "RL" : "FL";
    const std::string r = rear ? "RR" : "FR";
    const std::uint32_t ws_id = rear ? kIdWheelSpeedRear : kIdWheelSpeedFront;
    c.push_back({ws_id, rear ? "WHEEL_SPEED_REAR" : "WHEEL_SPEED_FRONT",
                 {"WheelSpeed" + l, "WheelSpeed" + r, "WheelSpeed" + l + "Valid",
                  "WheelSpeed" + r + "Valid"},
                 [=](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                   WheelSpeedSignals s;
                   s.left_radps = f32(v, "WheelSpeed" + l);
                   s.right_radps = f32(v, "WheelSpeed" + r);
                   s.left_valid = flag(v, "WheelSpeed" + l + "Valid");
                   s.right_valid = flag(v, "WheelSpeed" + r + "Valid");
                   pack_wheel_speed(ws_id, s, k, f);
                 },
                 [=](const CanFrame& f, std::map<std::string, double>& v) {
                   WheelSpeedSignals s;
                   if (f.id != ws_id || !unpack_wheel_speed(f, s)) return false;
                   v["WheelSpeed" + l] = s.left_radps;
                   v["WheelSpeed" + r] = s.right_radps;
                   v["WheelSpeed" + l + "Valid"] = b2d(s.left_valid);
                   v["WheelSpeed" + r + "Valid"] = b2d(s.right_valid);
                   return true;
                 }});
    const std::uint32_t mc_id = rear ? kIdMotorCurrentRear : kIdMotorCurrentFront;
    c.push_back({mc_id, rear ? "MOTOR_CURRENT_REAR" : "MOTOR_CURRENT_FRONT",
                 {"MotorCurrent" + l, "MotorCurrent" + r, "MotorCurrent" + l + "Valid",
                  "MotorCurrent" + r + "Valid"},
                 [=](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                   MotorCurrentSignals s;
                   s.left_a = f32(v, "MotorCurrent" + l);
                   s.right_a = f32(v, "MotorCurrent" + r);
                   s.left_valid = flag(v, "MotorCurrent" + l + "Valid");
                   s.right_valid = flag(v, "MotorCurrent" + r + "Valid");
                   pack_motor_current(mc_id, s, k, f);
                 },
                 [=](const CanFrame& f, std::map<std::string, double>& v) {
                   MotorCurrentSignals s;
                   if (f.id != mc_id || !unpack_motor_current(f, s)) return false;
                   v["MotorCurrent" + l] = s.left_a;
                   v["MotorCurrent" + r] = s.right_a;
                   v["MotorCurrent" + l + "Valid"] = b2d(s.left_valid);
                   v["MotorCurrent" + r + "Valid"] = b2d(s.right_valid);
                   return true;
                 }});
  }
  c.push_back({kIdGroundSpeed, "GROUND_SPEED",
               {"LongSpeed", "LongSpeedValid"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 GroundSpeedSignals s;
                 s.long_speed_mps = f32(v, "LongSpeed");
                 s.valid = flag(v, "LongSpeedValid");
                 pack_ground_speed(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 GroundSpeedSignals s;
                 if (!unpack_ground_speed(f, s)) return false;
                 v["LongSpeed"] = s.long_speed_mps;
                 v["LongSpeedValid"] = b2d(s.valid);
                 return true;
               }});
  c.push_back({kIdBetaMu, "BETA_MU",
               {"BodySlipAngle", "RoadFriction", "VehicleSpeed", "BetaValid", "MuIdentified",
                "Degraded", "TireSaturation"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 BetaMuSignals s;
                 s.body_slip_angle_rad = f32(v, "BodySlipAngle");
                 s.road_friction = f32(v, "RoadFriction");
                 s.vehicle_speed_mps = f32(v, "VehicleSpeed");
                 s.status.flags.beta_valid = flag(v, "BetaValid");
                 s.status.flags.mu_identified = flag(v, "MuIdentified");
                 s.status.flags.degraded = flag(v, "Degraded");
                 s.status.flags.tire_saturation = flag(v, "TireSaturation");
                 pack_beta_mu(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 BetaMuSignals s;
                 if (!unpack_beta_mu(f, s)) return false;
                 v["BodySlipAngle"] = s.body_slip_angle_rad;
                 v["RoadFriction"] = s.road_friction;
                 v["VehicleSpeed"] = s.vehicle_speed_mps;
                 v["BetaValid"] = b2d(s.status.flags.beta_valid);
                 v["MuIdentified"] = b2d(s.status.flags.mu_identified);
                 v["Degraded"] = b2d(s.status.flags.degraded);
                 v["TireSaturation"] = b2d(s.status.flags.tire_saturation);
                 return true;
               }});
  c.push_back({kIdObserverState, "OBSERVER_STATE",
               {"YawRateEstimate", "FrontSlipAngle", "RearSlipAngle", "FaultCode"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 ObserverStateSignals s;
                 s.yaw_rate_estimate_radps = f32(v, "YawRateEstimate");
                 s.front_slip_angle_rad = f32(v, "FrontSlipAngle");
                 s.rear_slip_angle_rad = f32(v, "RearSlipAngle");
                 s.fault_code = static_cast<std::uint8_t>(f32(v, "FaultCode"));
                 pack_observer_state(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 ObserverStateSignals s;
                 if (!unpack_observer_state(f, s)) return false;
                 v["YawRateEstimate"] = s.yaw_rate_estimate_radps;
                 v["FrontSlipAngle"] = s.front_slip_angle_rad;
                 v["RearSlipAngle"] = s.rear_slip_angle_rad;
                 v["FaultCode"] = s.fault_code;
                 return true;
               }});
  c.push_back({kIdBetamuInfo, "BETAMU_INFO",
               {"SwVersionMajor", "SwVersionMinor", "SwVersionPatch", "ConfigHash"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 BetamuInfoSignals s;
                 s.version_major = static_cast<std::uint8_t>(v.at("SwVersionMajor"));
                 s.version_minor = static_cast<std::uint8_t>(v.at("SwVersionMinor"));
                 s.version_patch = static_cast<std::uint8_t>(v.at("SwVersionPatch"));
                 s.config_hash24 = static_cast<std::uint32_t>(v.at("ConfigHash"));
                 pack_betamu_info(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 BetamuInfoSignals s;
                 if (!unpack_betamu_info(f, s)) return false;
                 v["SwVersionMajor"] = s.version_major;
                 v["SwVersionMinor"] = s.version_minor;
                 v["SwVersionPatch"] = s.version_patch;
                 v["ConfigHash"] = s.config_hash24;
                 return true;
               }});
  c.push_back({kIdFrictionDetail, "FRICTION_DETAIL",
               {"MuLowerBound", "MuUncertainty", "CorneringScale", "LowerBoundValid",
                "MuFromLongitudinal", "MuFromLateral", "MuHeld"},
               [](const std::map<std::string, double>& v, std::uint8_t k, CanFrame& f) {
                 FrictionDetailSignals s;
                 s.mu_lower_bound = f32(v, "MuLowerBound");
                 s.mu_uncertainty = f32(v, "MuUncertainty");
                 s.cornering_scale = f32(v, "CorneringScale");
                 s.status.flags.lower_bound_valid = flag(v, "LowerBoundValid");
                 s.status.flags.mu_from_longitudinal = flag(v, "MuFromLongitudinal");
                 s.status.flags.mu_from_lateral = flag(v, "MuFromLateral");
                 s.status.flags.mu_held = flag(v, "MuHeld");
                 pack_friction_detail(s, k, f);
               },
               [](const CanFrame& f, std::map<std::string, double>& v) {
                 FrictionDetailSignals s;
                 if (!unpack_friction_detail(f, s)) return false;
                 v["MuLowerBound"] = s.mu_lower_bound;
                 v["MuUncertainty"] = s.mu_uncertainty;
                 v["CorneringScale"] = s.cornering_scale;
                 v["LowerBoundValid"] = b2d(s.status.flags.lower_bound_valid);
                 v["MuFromLongitudinal"] = b2d(s.status.flags.mu_from_longitudinal);
                 v["MuFromLateral"] = b2d(s.status.flags.mu_from_lateral);
                 v["MuHeld"] = b2d(s.status.flags.mu_held);
                 return true;
               }});
  return c;
}

std::string counter_name(const CodecMessage& m) { return std::string(m.name) + "_Counter"; }
std::string crc_name(const CodecMessage& m) { return std::string(m.name) + "_CRC"; }

// The DBC of the running test, loaded in setup and released in teardown
// (CppUTest's leak detector checks every test on its own).
const Dbc* g_dbc = nullptr;

const Dbc& the_dbc() { return *g_dbc; }

const DbcMessage& dbc_message(const CodecMessage& m) {
  const DbcMessage* d = the_dbc().find_message(m.id);
  if (d == nullptr) FAIL((std::string("message missing from the DBC: ") + m.name).c_str());
  return *d;
}

const DbcSignal& dbc_signal(const DbcMessage& d, const std::string& name) {
  const DbcSignal* s = d.find_signal(name);
  if (s == nullptr) FAIL(("signal missing from the DBC: " + d.name + "." + name).c_str());
  return *s;
}

// A physical value exactly representable by the DBC's raw encoding.
double phys_of(const DbcSignal& s, std::int64_t raw) {
  return static_cast<double>(raw) * s.factor + s.offset;
}

// The codec computes in float: allow the float rounding of raw * scale.
void check_phys(double expected, double got, const std::string& what) {
  const double tol = 1e-6 * std::fabs(expected) + 1e-9;
  if (std::fabs(expected - got) > tol) {
    FAIL((what + ": expected " + std::to_string(expected) + ", got " + std::to_string(got))
             .c_str());
  }
}

std::vector<std::int64_t> probe_raws(const DbcSignal& s, std::mt19937& rng) {
  std::vector<std::int64_t> raws = {raw_min(s), raw_max(s), 0, 1};
  if (s.is_signed) raws.push_back(-1);
  std::uniform_int_distribution<std::int64_t> dist(raw_min(s), raw_max(s));
  for (int i = 0; i < 50; ++i) raws.push_back(dist(rng));
  return raws;
}

// The DBC's GenMsgCycleTime attribute per message id, ms (BA_ lines; the DBC
// reader keeps no attributes).
std::map<std::uint32_t, std::uint64_t> dbc_cycle_times_ms() {
  std::ifstream in(std::string(BETAMU_SOURCE_DIR) + "/config/can/betamu.dbc");
  std::map<std::uint32_t, std::uint64_t> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string ba, attr, bo;
    std::uint32_t id = 0;
    std::uint64_t ms = 0;
    if (ls >> ba >> attr >> bo >> id >> ms && ba == "BA_" && attr == "\"GenMsgCycleTime\"" &&
        bo == "BO_") {
      out[id] = ms;
    }
  }
  return out;
}

// One row of either table against its DBC message.
void check_row_against_dbc(const char* name, std::uint32_t id, std::uint8_t dlc,
                           std::uint64_t period_us, bool sent_by_betamu,
                           const std::map<std::uint32_t, std::uint64_t>& cycles) {
  const DbcMessage* d = the_dbc().find_message(id);
  if (d == nullptr) FAIL((std::string("table row missing from the DBC: ") + name).c_str());
  STRCMP_EQUAL(d->name.c_str(), name);
  CHECK_FALSE(d->extended);
  UNSIGNED_LONGS_EQUAL_TEXT(d->dlc, dlc, name);
  const auto c = cycles.find(id);
  CHECK_TEXT(c != cycles.end(), (std::string("no GenMsgCycleTime in the DBC: ") + name).c_str());
  UNSIGNED_LONGS_EQUAL_TEXT(c->second * 1000u, period_us, name);
  CHECK_EQUAL_TEXT(sent_by_betamu, d->transmitter == "BETAMU", name);
}

}  // namespace

TEST_GROUP(dbc_agreement) {
  Dbc loaded;
  void setup() override {
    std::string error;
    if (!betamu::canlog::read_dbc(std::string(BETAMU_SOURCE_DIR) + "/config/can/betamu.dbc", loaded,
                                  error)) {
      FAIL(error.c_str());
    }
    g_dbc = &loaded;
  }
  void teardown() override {
    g_dbc = nullptr;
    loaded = Dbc{};
  }
};

TEST(dbc_agreement, same_messages_names_dlc_and_standard_ids) {
  const Dbc& dbc = the_dbc();
  const std::vector<CodecMessage> codec = codec_messages();
  UNSIGNED_LONGS_EQUAL(codec.size(), dbc.messages.size());  // nothing extra in the DBC
  for (const CodecMessage& m : codec) {
    const DbcMessage& d = dbc_message(m);
    STRCMP_EQUAL(m.name, d.name.c_str());
    CHECK_FALSE(d.extended);
    UNSIGNED_LONGS_EQUAL(kDlc, d.dlc);
    const bool sent_by_betamu = m.id >= 0x200u;
    STRCMP_EQUAL_TEXT(sent_by_betamu ? "BETAMU" : d.transmitter.c_str(), d.transmitter.c_str(),
                      d.name.c_str());
    if (!sent_by_betamu) {
      // Inputs are received by betamu.
      CHECK_TRUE(d.transmitter != "BETAMU");
      for (const DbcSignal& s : d.signals) {
        UNSIGNED_LONGS_EQUAL(1u, s.receivers.size());
        STRCMP_EQUAL("BETAMU", s.receivers[0].c_str());
      }
    }
    bool node_known = false;
    for (const std::string& n : dbc.nodes) node_known = node_known || n == d.transmitter;
    CHECK_TEXT(node_known, d.transmitter.c_str());
  }
}

TEST(dbc_agreement, every_codec_signal_is_in_the_dbc_and_every_dbc_signal_is_covered) {
  for (const CodecMessage& m : codec_messages()) {
    const DbcMessage& d = dbc_message(m);
    std::set<std::string> codec_names(m.signals.begin(), m.signals.end());
    codec_names.insert(counter_name(m));
    codec_names.insert(crc_name(m));
    std::set<std::string> dbc_names;
    for (const DbcSignal& s : d.signals) dbc_names.insert(s.name);
    for (const std::string& n : codec_names) {
      CHECK_TEXT(dbc_names.count(n) == 1, ("not in the DBC: " + d.name + "." + n).c_str());
    }
    for (const std::string& n : dbc_names) {
      CHECK_TEXT(codec_names.count(n) == 1, ("not covered by the codec: " + d.name + "." + n).c_str());
    }
  }
}

TEST(dbc_agreement, matrix_rules_hold_in_the_dbc) {
  for (const CodecMessage& m : codec_messages()) {
    const DbcMessage& d = dbc_message(m);
    for (const DbcSignal& s : d.signals) {
      const std::string what = d.name + "." + s.name;
      CHECK_TEXT(s.little_endian, what.c_str());  // Intel
      DOUBLES_EQUAL_TEXT(0.0, s.offset, 0.0, what.c_str());  // no offsets
      CHECK_TEXT(s.multiplex.empty(), what.c_str());
      // The range is the raw type's range times the factor.
      check_phys(phys_of(s, raw_min(s)), s.minimum, what + " minimum");
      check_phys(phys_of(s, raw_max(s)), s.maximum, what + " maximum");
    }
    const DbcSignal& counter = dbc_signal(d, counter_name(m));
    UNSIGNED_LONGS_EQUAL(48u, counter.start_bit);
    UNSIGNED_LONGS_EQUAL(4u, counter.length);
    CHECK_FALSE(counter.is_signed);
    const DbcSignal& crc = dbc_signal(d, crc_name(m));
    UNSIGNED_LONGS_EQUAL(56u, crc.start_bit);
    UNSIGNED_LONGS_EQUAL(8u, crc.length);
    CHECK_FALSE(crc.is_signed);
  }
}

// Codec -> DBC: every signal packed by the codec, alone and together with
// random values of all the others, is what the DBC description extracts.
TEST(dbc_agreement, codec_pack_is_extracted_by_the_dbc_for_every_signal) {
  std::mt19937 rng(2024);
  for (const CodecMessage& m : codec_messages()) {
    const DbcMessage& d = dbc_message(m);
    for (const std::string& name : m.signals) {
      const DbcSignal& s = dbc_signal(d, name);
      for (std::int64_t raw : probe_raws(s, rng)) {
        // This signal alone (the info frame needs all its keys).
        std::map<std::string, double> v;
        for (const std::string& other : m.signals) v[other] = 0.0;
        v[name] = phys_of(s, raw);
        const auto counter = static_cast<std::uint8_t>(rng() & 0xFu);
        CanFrame f;
        m.pack(v, counter, f);
        UNSIGNED_LONGS_EQUAL(m.id, f.id);
        const std::string what = d.name + "." + name + " raw " + std::to_string(raw);
        if (extract_raw(f, s) != raw) FAIL(("codec pack disagrees with DBC: " + what).c_str());
        for (const std::string& other : m.signals) {
          if (other != name && extract_raw(f, dbc_signal(d, other)) != 0) {
            FAIL(("packing " + what + " changed " + other).c_str());
          }
        }
        LONGS_EQUAL(counter, extract_raw(f, dbc_signal(d, counter_name(m))));
        LONGS_EQUAL(frame_crc(m.id, f.data), extract_raw(f, dbc_signal(d, crc_name(m))));
      }
    }
    // All signals at once, random raw values.
    for (int n = 0; n < 200; ++n) {
      std::map<std::string, double> v;
      std::map<std::string, std::int64_t> raws;
      for (const std::string& name : m.signals) {
        const DbcSignal& s = dbc_signal(d, name);
        std::uniform_int_distribution<std::int64_t> dist(raw_min(s), raw_max(s));
        raws[name] = dist(rng);
        v[name] = phys_of(s, raws[name]);
      }
      CanFrame f;
      m.pack(v, static_cast<std::uint8_t>(n), f);
      for (const std::string& name : m.signals) {
        LONGS_EQUAL_TEXT(raws[name], extract_raw(f, dbc_signal(d, name)), name.c_str());
      }
      LONGS_EQUAL(n & 0xF, extract_raw(f, dbc_signal(d, counter_name(m))));
    }
  }
}

// DBC -> codec: raw values inserted by the DBC description (with a counter and
// the CRC) are unpacked by the codec as raw * factor.
TEST(dbc_agreement, dbc_insert_is_unpacked_by_the_codec_for_every_signal) {
  std::mt19937 rng(99);
  for (const CodecMessage& m : codec_messages()) {
    const DbcMessage& d = dbc_message(m);
    for (int n = 0; n < 500; ++n) {
      CanFrame f;
      f.id = m.id;
      f.len = 8;
      std::map<std::string, std::int64_t> raws;
      for (const std::string& name : m.signals) {
        const DbcSignal& s = dbc_signal(d, name);
        std::uniform_int_distribution<std::int64_t> dist(raw_min(s), raw_max(s));
        raws[name] = n < 2 ? (n == 0 ? raw_min(s) : raw_max(s)) : dist(rng);
        insert_raw(f, s, raws[name]);
      }
      insert_raw(f, dbc_signal(d, counter_name(m)), n & 0xF);
      insert_raw(f, dbc_signal(d, crc_name(m)), frame_crc(m.id, f.data));
      std::map<std::string, double> v;
      CHECK_TRUE(m.unpack(f, v));
      for (const std::string& name : m.signals) {
        check_phys(phys_of(dbc_signal(d, name), raws[name]), v[name], d.name + "." + name);
      }
      UNSIGNED_LONGS_EQUAL(n & 0xF, frame_counter(f));
    }
  }
}

// No bit the codec writes is undescribed: with every signal at a value whose
// raw bits are all ones, clearing the bits of all DBC signals leaves zeros.
TEST(dbc_agreement, the_dbc_describes_every_bit_the_codec_writes) {
  for (const CodecMessage& m : codec_messages()) {
    const DbcMessage& d = dbc_message(m);
    std::map<std::string, double> v;
    for (const std::string& name : m.signals) {
      const DbcSignal& s = dbc_signal(d, name);
      v[name] = phys_of(s, s.is_signed ? -1 : raw_max(s));
    }
    CanFrame f;
    m.pack(v, 15, f);
    for (const DbcSignal& s : d.signals) insert_raw(f, s, 0);
    for (int i = 0; i < 64; ++i) {
      UNSIGNED_LONGS_EQUAL_TEXT(0u, f.data[i], d.name.c_str());
    }
    // And no two DBC signals overlap.
    std::set<std::uint32_t> used;
    for (const DbcSignal& s : d.signals) {
      for (std::uint32_t b : signal_bits(s)) {
        CHECK_TEXT(used.insert(b).second, (d.name + "." + s.name + " overlaps").c_str());
      }
    }
  }
}

TEST(dbc_agreement, scales_match_the_codec_constants) {
  struct Scale {
    const char* msg;
    const char* sig;
    float scale;
  };
  const Scale scales[] = {
      {"IMU", "YawRate", kScaleYawRate},
      {"IMU", "LatAccel", kScaleAccel},
      {"IMU", "LongAccel", kScaleAccel},
      {"STEERING", "SteeringWheelAngle", kScaleSteerAngle},
      {"STEERING", "SteeringWheelRate", kScaleSteerRate},
      {"WHEEL_SPEED_FRONT", "WheelSpeedFL", kScaleWheelSpeed},
      {"WHEEL_SPEED_REAR", "WheelSpeedRR", kScaleWheelSpeed},
      {"MOTOR_CURRENT_FRONT", "MotorCurrentFR", kScaleMotorCurrent},
      {"MOTOR_CURRENT_REAR", "MotorCurrentRL", kScaleMotorCurrent},
      {"GROUND_SPEED", "LongSpeed", kScaleLongSpeed},
      {"BETA_MU", "BodySlipAngle", kScaleSlipAngle},
      {"BETA_MU", "RoadFriction", kScaleFriction},
      {"BETA_MU", "VehicleSpeed", kScaleVehicleSpeed},
      {"OBSERVER_STATE", "YawRateEstimate", kScaleYawRate},
      {"OBSERVER_STATE", "FrontSlipAngle", kScaleSlipAngle},
      {"OBSERVER_STATE", "RearSlipAngle", kScaleSlipAngle},
      {"FRICTION_DETAIL", "MuLowerBound", kScaleMuLowerBound},
      {"FRICTION_DETAIL", "MuUncertainty", kScaleMuUncertainty},
      {"FRICTION_DETAIL", "CorneringScale", kScaleCorneringScale},
  };
  for (const Scale& s : scales) {
    const DbcMessage* d = the_dbc().find_message(s.msg);
    CHECK(d != nullptr);
    const DbcSignal& sig = dbc_signal(*d, s.sig);
    // The float constant is the nearest float to the DBC's decimal factor.
    CHECK_TEXT(static_cast<float>(sig.factor) == s.scale, s.sig);
  }
}

TEST(dbc_agreement, nodes_comments_and_fault_code_descriptions) {
  const Dbc& dbc = the_dbc();
  const std::set<std::string> nodes(dbc.nodes.begin(), dbc.nodes.end());
  for (const char* n : {"IMU", "STEERING", "WHEELS", "INVERTERS", "GNSS", "BETAMU"}) {
    CHECK_TEXT(nodes.count(n) == 1, n);
  }
  CHECK_FALSE(dbc.comment.empty());
  for (const DbcMessage& m : dbc.messages) CHECK_TEXT(!m.comment.empty(), m.name.c_str());
  const DbcSignal& fc = dbc_signal(*dbc.find_message(kIdObserverState), "FaultCode");
  CHECK_FALSE(fc.comment.empty());
  UNSIGNED_LONGS_EQUAL(16u, fc.values.size());
  for (std::size_t i = 0; i < fc.values.size(); ++i) {
    LONGS_EQUAL(static_cast<long>(i), static_cast<long>(fc.values[i].first));
    CHECK_FALSE(fc.values[i].second.empty());
  }
  STRCMP_EQUAL("None", fc.values[0].second.c_str());
  STRCMP_EQUAL("BusOffOrTxFailure", fc.values[9].second.c_str());
  // 10..15: the plausibility codes, in the order of task::FaultCode.
  STRCMP_EQUAL("YawRateImplausible", fc.values[10].second.c_str());
  STRCMP_EQUAL("LatAccelImplausible", fc.values[11].second.c_str());
  STRCMP_EQUAL("LongAccelImplausible", fc.values[12].second.c_str());
  STRCMP_EQUAL("SteeringImplausible", fc.values[13].second.c_str());
  STRCMP_EQUAL("WheelSpeedImplausible", fc.values[14].second.c_str());
  STRCMP_EQUAL("GroundSpeedImplausible", fc.values[15].second.c_str());
}

// The matrix's 0x203 layout, signal by signal, stated here independently of
// both the DBC and the codec (a swap of two status bits in both would pass
// the agreement tests above), and every signal of the frames betamu sends
// every period carries a comment.
TEST(dbc_agreement, friction_detail_layout_and_comments) {
  const DbcMessage* d = the_dbc().find_message(kIdFrictionDetail);
  CHECK(d != nullptr);
  STRCMP_EQUAL("FRICTION_DETAIL", d->name.c_str());
  STRCMP_EQUAL("BETAMU", d->transmitter.c_str());
  struct Layout {
    const char* name;
    std::uint32_t start, length;
    double factor;
  };
  const Layout layout[] = {
      {"MuLowerBound", 0, 16, 0.001},    {"MuUncertainty", 16, 16, 0.001},
      {"CorneringScale", 32, 16, 0.001}, {"FRICTION_DETAIL_Counter", 48, 4, 1.0},
      {"LowerBoundValid", 52, 1, 1.0},   {"MuFromLongitudinal", 53, 1, 1.0},
      {"MuFromLateral", 54, 1, 1.0},     {"MuHeld", 55, 1, 1.0},
      {"FRICTION_DETAIL_CRC", 56, 8, 1.0},
  };
  UNSIGNED_LONGS_EQUAL(sizeof(layout) / sizeof(layout[0]), d->signals.size());
  for (const Layout& l : layout) {
    const DbcSignal& s = dbc_signal(*d, l.name);
    UNSIGNED_LONGS_EQUAL_TEXT(l.start, s.start_bit, l.name);
    UNSIGNED_LONGS_EQUAL_TEXT(l.length, s.length, l.name);
    CHECK_FALSE_TEXT(s.is_signed, l.name);  // uint16, bits, counter, CRC
    DOUBLES_EQUAL_TEXT(l.factor, s.factor, 0.0, l.name);
    CHECK_TEXT(!s.comment.empty(), l.name);
  }
  for (std::uint32_t id : {kIdBetaMu, kIdObserverState, kIdFrictionDetail}) {
    const DbcMessage* m = the_dbc().find_message(id);
    CHECK(m != nullptr);
    for (const DbcSignal& s : m->signals) {
      CHECK_TEXT(!s.comment.empty(), (m->name + "." + s.name).c_str());
    }
  }
}

TEST(dbc_agreement, the_frame_table_is_the_dbc) {
  const std::map<std::uint32_t, std::uint64_t> cycles = dbc_cycle_times_ms();
  std::set<std::uint32_t> table_ids;
  for (const RxFrameRow& r : kRxFrames) {
    check_row_against_dbc(r.name, r.id, r.dlc, r.period_us, false, cycles);
    table_ids.insert(r.id);
  }
  for (const TxFrameRow& r : kTxFrames) {
    check_row_against_dbc(r.name, r.id, r.dlc, r.period_us, true, cycles);
    table_ids.insert(r.id);
  }
  UNSIGNED_LONGS_EQUAL(kRxMsgCount + kTxFrameCount, table_ids.size());  // no id twice
  // Every DBC message is a row of the table.
  for (const DbcMessage& d : the_dbc().messages) {
    CHECK_TEXT(table_ids.count(d.id) == 1, ("DBC message not in the frame table: " + d.name).c_str());
  }
  UNSIGNED_LONGS_EQUAL(the_dbc().messages.size(), table_ids.size());
  UNSIGNED_LONGS_EQUAL(the_dbc().messages.size(), cycles.size());
}
