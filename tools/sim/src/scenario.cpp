// Scenario loader: strict TOML reading (unknown keys, wrong types and values out
// of range are refused with "FILE: KEY: reason"), with `base = "NAME"` to
// derive a scenario from another one (tables merge, everything else replaces).
#include "betamu/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "betamu/config/data_dir.hpp"

namespace betamu::sim {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Names
// ---------------------------------------------------------------------------

namespace {

// The frames' scenario-file names: the frame table's DBC names in lower case,
// built at compile time (no allocation: the test harness' leak check).
constexpr std::size_t kFrameNameMax = 40;  ///< room for the longest DBC name and its NUL
struct FrameNames {
  char name[kFrameCount][kFrameNameMax] = {};
};
constexpr FrameNames make_frame_names() {
  FrameNames out{};
  for (std::size_t i = 0; i < kFrameCount; ++i) {
    const char* c = protocol::kRxFrames[i].name;
    for (std::size_t k = 0; c[k] != '\0' && k + 1 < kFrameNameMax; ++k) {
      out.name[i][k] = (c[k] >= 'A' && c[k] <= 'Z') ? static_cast<char>(c[k] - 'A' + 'a') : c[k];
    }
  }
  return out;
}
constexpr bool frame_names_fit() {
  for (std::size_t i = 0; i < kFrameCount; ++i) {
    std::size_t n = 0;
    while (protocol::kRxFrames[i].name[n] != '\0') ++n;
    if (n + 1 > kFrameNameMax) return false;
  }
  return true;
}
static_assert(frame_names_fit(), "a frame name longer than kFrameNameMax - 1");
constexpr FrameNames kFrameNames = make_frame_names();

constexpr const char* kSignalNames[kSignalCount] = {
    "yaw_rate",         "lat_accel",        "long_accel",       "steering_angle",
    "steering_rate",    "wheel_speed_fl",   "wheel_speed_fr",   "wheel_speed_rl",
    "wheel_speed_rr",   "motor_current_fl", "motor_current_fr", "motor_current_rl",
    "motor_current_rr", "ground_speed"};

bool frames_from_name(const std::string& n, std::vector<SensorFrame>& out) {
  if (n == "wheel_speed") {
    out.push_back(SensorFrame::WheelSpeedFront);
    out.push_back(SensorFrame::WheelSpeedRear);
    return true;
  }
  if (n == "motor_current") {
    out.push_back(SensorFrame::MotorCurrentFront);
    out.push_back(SensorFrame::MotorCurrentRear);
    return true;
  }
  for (std::size_t i = 0; i < kFrameCount; ++i) {
    if (n == kFrameNames.name[i]) {
      out.push_back(static_cast<SensorFrame>(i));
      return true;
    }
  }
  return false;
}

bool signals_from_name(const std::string& n, std::vector<Signal>& out) {
  if (n == "wheel_speed") {
    for (Signal s : {Signal::WheelSpeedFL, Signal::WheelSpeedFR, Signal::WheelSpeedRL,
                     Signal::WheelSpeedRR})
      out.push_back(s);
    return true;
  }
  if (n == "motor_current") {
    for (Signal s : {Signal::MotorCurrentFL, Signal::MotorCurrentFR, Signal::MotorCurrentRL,
                     Signal::MotorCurrentRR})
      out.push_back(s);
    return true;
  }
  for (std::size_t i = 0; i < kSignalCount; ++i) {
    if (n == kSignalNames[i]) {
      out.push_back(static_cast<Signal>(i));
      return true;
    }
  }
  return false;
}

}  // namespace

const char* frame_name(SensorFrame f) {
  const auto i = static_cast<std::size_t>(f);
  return i < kFrameCount ? kFrameNames.name[i] : "?";
}

const char* signal_name(Signal s) {
  const auto i = static_cast<std::size_t>(s);
  return i < kSignalCount ? kSignalNames[i] : "?";
}

SensorFrame frame_of(Signal s) {
  switch (s) {
    case Signal::YawRate:
    case Signal::LatAccel:
    case Signal::LongAccel: return SensorFrame::Imu;
    case Signal::SteeringAngle:
    case Signal::SteeringRate: return SensorFrame::Steering;
    case Signal::WheelSpeedFL:
    case Signal::WheelSpeedFR: return SensorFrame::WheelSpeedFront;
    case Signal::WheelSpeedRL:
    case Signal::WheelSpeedRR: return SensorFrame::WheelSpeedRear;
    case Signal::MotorCurrentFL:
    case Signal::MotorCurrentFR: return SensorFrame::MotorCurrentFront;
    case Signal::MotorCurrentRL:
    case Signal::MotorCurrentRR: return SensorFrame::MotorCurrentRear;
    case Signal::GroundSpeed:
    case Signal::Count: break;
  }
  return SensorFrame::GroundSpeed;
}

SensorConfig default_sensor_config() {
  SensorConfig c;
  auto set = [&c](Signal s, double noise) { c.channels[static_cast<std::size_t>(s)].noise_std = noise; };
  set(Signal::YawRate, 0.001);       // rad/s
  set(Signal::LatAccel, 0.02);       // m/s^2
  set(Signal::LongAccel, 0.02);      // m/s^2
  set(Signal::SteeringAngle, 0.0005);  // rad at the steering wheel
  set(Signal::SteeringRate, 0.01);   // rad/s
  for (Signal s : {Signal::WheelSpeedFL, Signal::WheelSpeedFR, Signal::WheelSpeedRL,
                   Signal::WheelSpeedRR})
    set(s, 0.02);                    // rad/s
  for (Signal s : {Signal::MotorCurrentFL, Signal::MotorCurrentFR, Signal::MotorCurrentRL,
                   Signal::MotorCurrentRR})
    set(s, 0.1);                     // A
  set(Signal::GroundSpeed, 0.02);    // m/s
  return c;
}

double RoadConfig::mu_at(double where) const {
  double value = mu;
  // Steps in order of their position; each blends over `transition`.
  std::vector<std::pair<double, double>> sorted = steps;
  std::sort(sorted.begin(), sorted.end());
  for (const auto& st : sorted) {
    if (where < st.first) break;
    const double w = transition > 0.0 ? std::min((where - st.first) / transition, 1.0) : 1.0;
    value = value + w * (st.second - value);
  }
  for (const auto& p : patches) {
    if (where >= p[0] && where < p[1]) {
      double w = 1.0;
      if (transition > 0.0) {
        w = std::min({(where - p[0]) / transition, (p[1] - where) / transition, 1.0});
      }
      value = value + w * (p[2] - value);
    }
  }
  return value;
}

// ---------------------------------------------------------------------------
// Truth overrides of vehicle-file keys
// ---------------------------------------------------------------------------

namespace {

struct OverrideKey {
  const char* key;
  double TruthVehicle::*member;
  double lo;
  double hi;
};

const OverrideKey kOverrideKeys[] = {
    {"vehicle.mass", &TruthVehicle::mass_kg, 0.0, 1e5},
    {"vehicle.yaw_inertia", &TruthVehicle::yaw_inertia_kgm2, 0.0, 1e6},
    {"vehicle.cg_to_front_axle", &TruthVehicle::lf_m, 0.0, 5.0},
    {"vehicle.cg_to_rear_axle", &TruthVehicle::lr_m, 0.0, 5.0},
    {"vehicle.track_front", &TruthVehicle::track_front_m, 0.0, 10.0},
    {"vehicle.track_rear", &TruthVehicle::track_rear_m, 0.0, 10.0},
    {"vehicle.cg_height", &TruthVehicle::cg_height_m, 0.0, 10.0},
    {"vehicle.steering_ratio", &TruthVehicle::steering_ratio, 1.0, 40.0},
    {"wheel.radius", &TruthVehicle::wheel_radius_m, 0.0, 5.0},
    {"wheel.inertia", &TruthVehicle::wheel_inertia_kgm2, 0.0, 1000.0},
    {"wheel.motor_torque_constant", &TruthVehicle::motor_torque_constant_nm_per_a, 0.0, 1000.0},
    {"tire.cornering_stiffness_front", &TruthVehicle::cornering_stiffness_front_n_per_rad, 0.0,
     1e7},
    {"tire.cornering_stiffness_rear", &TruthVehicle::cornering_stiffness_rear_n_per_rad, 0.0, 1e7},
    {"tire.longitudinal_stiffness", &TruthVehicle::longitudinal_stiffness, 0.0, 1000.0},
};

const OverrideKey* find_override(const std::string& key) {
  for (const auto& k : kOverrideKeys) {
    if (key == k.key) return &k;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------
// Strict TOML reading
// ---------------------------------------------------------------------------

class Ctx {
 public:
  explicit Ctx(std::string file) : file_(std::move(file)) {}

  bool fail(const std::string& key, const std::string& reason) {
    if (error_.empty()) error_ = file_ + ": " + key + ": " + reason;
    return false;
  }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  void use(const std::string& key) { used_.insert(key); }
  bool used(const std::string& key) const { return used_.count(key) != 0; }

 private:
  std::string file_;
  std::string error_;
  std::set<std::string> used_;
};

std::string join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

const toml::node* node_of(Ctx& ctx, const toml::table& t, const std::string& prefix,
                          const char* key) {
  const toml::node* n = t.get(key);
  if (n != nullptr) ctx.use(join(prefix, key));
  return n;
}

bool as_number(const toml::node& n, double& out) {
  if (const auto* i = n.as_integer()) {
    out = static_cast<double>(i->get());
    return true;
  }
  if (const auto* f = n.as_floating_point()) {
    out = f->get();
    return true;
  }
  return false;
}

/// Reads an optional number in [lo, hi] (inclusive). Absent: out unchanged.
bool get_number(Ctx& ctx, const toml::table& t, const std::string& prefix, const char* key,
                double& out, double lo, double hi, bool lo_exclusive = false) {
  const toml::node* n = node_of(ctx, t, prefix, key);
  if (n == nullptr) return true;
  double v = 0.0;
  if (!as_number(*n, v)) return ctx.fail(join(prefix, key), "expected a number");
  if (!std::isfinite(v)) return ctx.fail(join(prefix, key), "must be finite");
  if (v < lo || v > hi || (lo_exclusive && v <= lo)) {
    std::ostringstream os;
    os << "out of range " << (lo_exclusive ? "(" : "[") << lo << ", " << hi << "]";
    return ctx.fail(join(prefix, key), os.str());
  }
  out = v;
  return true;
}

bool get_bool(Ctx& ctx, const toml::table& t, const std::string& prefix, const char* key,
              std::optional<bool>& out) {
  const toml::node* n = node_of(ctx, t, prefix, key);
  if (n == nullptr) return true;
  const auto* b = n->as_boolean();
  if (b == nullptr) return ctx.fail(join(prefix, key), "expected true or false");
  out = b->get();
  return true;
}

bool get_string(Ctx& ctx, const toml::table& t, const std::string& prefix, const char* key,
                std::string& out, bool required = false) {
  const toml::node* n = node_of(ctx, t, prefix, key);
  if (n == nullptr) {
    return required ? ctx.fail(join(prefix, key), "missing required key") : true;
  }
  const auto* s = n->as_string();
  if (s == nullptr) return ctx.fail(join(prefix, key), "expected a string");
  out = s->get();
  return true;
}

const toml::table* get_table(Ctx& ctx, const toml::table& t, const std::string& prefix,
                             const char* key) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return nullptr;
  const auto* tt = n->as_table();
  if (tt == nullptr) {
    ctx.fail(join(prefix, key), "expected a table");
    return nullptr;
  }
  return tt;
}

/// A string or an array of strings.
bool get_names(Ctx& ctx, const toml::table& t, const std::string& prefix, const char* key,
               std::vector<std::string>& out) {
  const toml::node* n = node_of(ctx, t, prefix, key);
  if (n == nullptr) return true;
  if (const auto* s = n->as_string()) {
    out.push_back(s->get());
    return true;
  }
  if (const auto* a = n->as_array()) {
    for (const auto& e : *a) {
      const auto* s = e.as_string();
      if (s == nullptr) return ctx.fail(join(prefix, key), "expected a string or strings");
      out.push_back(s->get());
    }
    return true;
  }
  return ctx.fail(join(prefix, key), "expected a string or an array of strings");
}

/// Reports every leaf of t that was not read.
void check_unknown(Ctx& ctx, const toml::table& t, const std::string& prefix) {
  for (const auto& [k, v] : t) {
    const std::string key = join(prefix, std::string(k.str()));
    if (const auto* sub = v.as_table()) {
      check_unknown(ctx, *sub, key);
      continue;
    }
    if (const auto* arr = v.as_array()) {
      if (!arr->empty() && arr->is_array_of_tables()) {
        for (std::size_t i = 0; i < arr->size(); ++i) {
          check_unknown(ctx, *arr->get(i)->as_table(), key + "[" + std::to_string(i) + "]");
        }
        continue;
      }
    }
    if (!ctx.used(key)) ctx.fail(key, "unknown key");
  }
}

void merge_into(toml::table& base, const toml::table& over) {
  for (const auto& [k, v] : over) {
    toml::node* existing = base.get(k);
    if (existing != nullptr && existing->is_table() && v.is_table()) {
      merge_into(*existing->as_table(), *v.as_table());
      continue;
    }
    // A structured binding cannot be captured by a lambda in C++17 (clang
    // refuses it; GCC accepts it as an extension): capture a reference.
    const toml::key& key = k;
    v.visit([&](const auto& concrete) { base.insert_or_assign(key, concrete); });
  }
}

bool parse_file_table(const std::string& path, toml::table& out, std::string& error) {
  try {
    out = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << path << ":" << e.source().begin.line << ": " << e.description();
    error = os.str();
    return false;
  }
  return true;
}

/// Parses path and its `base` chain into one merged table.
bool load_merged(const std::string& path, toml::table& out, std::string& error, int depth) {
  if (depth > 8) {
    error = path + ": base: chain of base scenarios too deep (cycle?)";
    return false;
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    error = path + ": cannot read file";
    return false;
  }
  toml::table own;
  if (!parse_file_table(path, own, error)) return false;
  const toml::node* b = own.get("base");
  if (b == nullptr) {
    out = std::move(own);
    return true;
  }
  const auto* bs = b->as_string();
  if (bs == nullptr || bs->get().empty()) {
    error = path + ": base: expected the name of a scenario";
    return false;
  }
  const std::string base_path =
      (fs::path(path).parent_path() / (bs->get() + ".toml")).string();
  toml::table merged;
  if (!load_merged(base_path, merged, error, depth + 1)) return false;
  own.erase("base");
  merge_into(merged, own);
  merged.erase("base");
  out = std::move(merged);
  return true;
}

bool read_segment(Ctx& ctx, const toml::table& t, const std::string& prefix, Segment& seg) {
  std::string type;
  if (!get_string(ctx, t, prefix, "type", type, true)) return false;
  if (!segment_type_from_name(type, seg.type)) {
    return ctx.fail(join(prefix, "type"),
                    "unknown segment type '" + type +
                        "' (constant, step, ramp, sine, sine_dwell, lane_change, table)");
  }
  const double inf = std::numeric_limits<double>::infinity();
  constexpr double kBig = 1e6;
  switch (seg.type) {
    case SegmentType::Constant:
    case SegmentType::Step:
    case SegmentType::Ramp: {
      if (!get_number(ctx, t, prefix, "start", seg.start_s, 0.0, kBig)) return false;
      double end = inf;
      if (!get_number(ctx, t, prefix, "end", end, 0.0, kBig)) return false;
      seg.end_s = end;
      if (t.get("value") == nullptr) return ctx.fail(join(prefix, "value"), "missing required key");
      if (!get_number(ctx, t, prefix, "value", seg.value, -kBig, kBig)) return false;
      if (seg.type == SegmentType::Step &&
          !get_number(ctx, t, prefix, "ramp", seg.ramp_s, 0.0, 100.0))
        return false;
      if (seg.type == SegmentType::Ramp && !(std::isfinite(seg.end_s) && seg.end_s > seg.start_s))
        return ctx.fail(join(prefix, "end"), "a ramp needs end > start");
      if (std::isfinite(seg.end_s) && seg.end_s < seg.start_s)
        return ctx.fail(join(prefix, "end"), "end before start");
      return true;
    }
    case SegmentType::Sine:
    case SegmentType::SineDwell:
    case SegmentType::LaneChange: {
      if (!get_number(ctx, t, prefix, "start", seg.start_s, 0.0, kBig)) return false;
      if (t.get("amplitude") == nullptr)
        return ctx.fail(join(prefix, "amplitude"), "missing required key");
      if (!get_number(ctx, t, prefix, "amplitude", seg.value, -kBig, kBig)) return false;
      if (seg.type == SegmentType::LaneChange) {
        if (t.get("duration") == nullptr)
          return ctx.fail(join(prefix, "duration"), "missing required key");
        return get_number(ctx, t, prefix, "duration", seg.duration_s, 0.0, 1000.0, true);
      }
      if (t.get("frequency") == nullptr)
        return ctx.fail(join(prefix, "frequency"), "missing required key");
      if (!get_number(ctx, t, prefix, "frequency", seg.frequency_hz, 0.0, 100.0, true))
        return false;
      if (seg.type == SegmentType::Sine)
        return get_number(ctx, t, prefix, "cycles", seg.cycles, 0.0, 1000.0, true);
      return get_number(ctx, t, prefix, "dwell", seg.dwell_s, 0.0, 100.0);
    }
    case SegmentType::Table: {
      const toml::node* n = node_of(ctx, t, prefix, "points");
      const auto* arr = n != nullptr ? n->as_array() : nullptr;
      if (arr == nullptr || arr->empty())
        return ctx.fail(join(prefix, "points"), "expected [[t, value], ...]");
      double last_t = -inf;
      for (const auto& e : *arr) {
        const auto* pair = e.as_array();
        double pt = 0.0;
        double pv = 0.0;
        if (pair == nullptr || pair->size() != 2 || !as_number(*pair->get(0), pt) ||
            !as_number(*pair->get(1), pv) || !std::isfinite(pt) || !std::isfinite(pv))
          return ctx.fail(join(prefix, "points"), "expected pairs of finite numbers [t, value]");
        if (pt < last_t) return ctx.fail(join(prefix, "points"), "times must not decrease");
        last_t = pt;
        seg.points.emplace_back(pt, pv);
      }
      return true;
    }
  }
  return true;
}

/// A profile table: optional unit (from `units`), an array `segments`.
bool read_profile(Ctx& ctx, const toml::table& root, const std::string& prefix, const char* key,
                  Profile& out,
                  const std::vector<std::pair<std::string, double>>& units = {}) {
  const std::string p = join(prefix, key);
  const toml::table* t = get_table(ctx, root, prefix, key);
  if (!ctx.ok()) return false;
  if (t == nullptr) return true;
  if (!units.empty()) {
    std::string unit = units.front().first;
    if (!get_string(ctx, *t, p, "unit", unit)) return false;
    bool found = false;
    for (const auto& u : units) {
      if (u.first == unit) {
        out.scale = u.second;
        found = true;
      }
    }
    if (!found) {
      std::string list;
      for (const auto& u : units) list += (list.empty() ? "" : ", ") + u.first;
      return ctx.fail(join(p, "unit"), "unknown unit '" + unit + "' (" + list + ")");
    }
  }
  const toml::node* n = node_of(ctx, *t, p, "segments");
  if (n == nullptr) return true;
  const auto* arr = n->as_array();
  if (arr == nullptr || (!arr->empty() && !arr->is_array_of_tables()))
    return ctx.fail(join(p, "segments"), "expected an array of tables");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    Segment seg;
    if (!read_segment(ctx, *arr->get(i)->as_table(), join(p, "segments") + "[" +
                                                          std::to_string(i) + "]",
                      seg))
      return false;
    out.segments.push_back(seg);
  }
  return true;
}

constexpr double kDeg = 0.017453292519943295;

bool read_scenario(Ctx& ctx, const toml::table& root, Scenario& sc) {
  const double inf = std::numeric_limits<double>::infinity();
  // [scenario]
  if (const toml::table* t = get_table(ctx, root, "", "scenario")) {
    if (!get_string(ctx, *t, "scenario", "description", sc.description)) return false;
    if (!get_number(ctx, *t, "scenario", "duration", sc.duration_s, 0.0, 600.0, true)) return false;
  }
  if (!ctx.ok()) return false;
  // [initial]
  if (const toml::table* t = get_table(ctx, root, "", "initial")) {
    if (!get_number(ctx, *t, "initial", "speed", sc.initial_speed_mps, -100.0, 100.0)) return false;
    if (t->get("speed_kmh") != nullptr) {
      if (t->get("speed") != nullptr) return ctx.fail("initial.speed_kmh", "give speed or speed_kmh");
      double kmh = 0.0;
      if (!get_number(ctx, *t, "initial", "speed_kmh", kmh, -360.0, 360.0)) return false;
      sc.initial_speed_mps = kmh / 3.6;
    }
    if (!get_number(ctx, *t, "initial", "yaw_rate", sc.initial_yaw_rate_radps, -5.0, 5.0))
      return false;
    if (!get_number(ctx, *t, "initial", "lateral_speed", sc.initial_lateral_speed_mps, -50.0, 50.0))
      return false;
  }
  if (!ctx.ok()) return false;
  // [tire_model]
  if (const toml::table* t = get_table(ctx, root, "", "tire_model")) {
    const std::string p = "tire_model";
    std::string model = "brush";
    if (!get_string(ctx, *t, p, "model", model)) return false;
    if (model == "brush") {
      sc.tire.model = TireModel::Brush;
    } else if (model == "magic_formula") {
      sc.tire.model = TireModel::MagicFormula;
    } else {
      return ctx.fail("tire_model.model", "unknown model '" + model + "' (brush, magic_formula)");
    }
    TireCoefficients& c = sc.tire;
    if (!get_number(ctx, *t, p, "stiffness_load_sensitivity", c.stiffness_load_sensitivity, 0.0, 0.45) ||
        !get_number(ctx, *t, p, "mu_load_sensitivity", c.mu_load_sensitivity, 0.0, 0.5) ||
        !get_number(ctx, *t, p, "mf_shape_lateral", c.mf_shape_lateral, 1.0, 1.9) ||
        !get_number(ctx, *t, p, "mf_shape_longitudinal", c.mf_shape_longitudinal, 1.0, 1.9) ||
        !get_number(ctx, *t, p, "mf_curvature_lateral", c.mf_curvature_lateral, -10.0, 1.0) ||
        !get_number(ctx, *t, p, "mf_curvature_longitudinal", c.mf_curvature_longitudinal, -10.0, 1.0))
      return false;
  }
  if (!ctx.ok()) return false;
  // [chassis]
  if (const toml::table* t = get_table(ctx, root, "", "chassis")) {
    const std::string p = "chassis";
    ChassisConfig& c = sc.chassis;
    if (!get_number(ctx, *t, p, "roll_stiffness_front_share", c.roll_stiffness_front_share, 0.0, 1.0) ||
        !get_number(ctx, *t, p, "load_transfer_time_constant", c.load_transfer_time_constant_s, 0.001, 1.0) ||
        !get_number(ctx, *t, p, "rolling_resistance", c.rolling_resistance, 0.0, 0.2) ||
        !get_number(ctx, *t, p, "drag_area", c.drag_area_m2, 0.0, 20.0) ||
        !get_number(ctx, *t, p, "air_density", c.air_density_kgpm3, 0.0, 5.0) ||
        !get_number(ctx, *t, p, "relaxation_length", c.relaxation_length_m, 0.01, 2.0) ||
        !get_number(ctx, *t, p, "slip_damping", c.slip_damping_s, 0.0, 0.05) ||
        !get_number(ctx, *t, p, "low_speed", c.low_speed_mps, 0.1, 5.0) ||
        !get_number(ctx, *t, p, "roll_gradient", c.roll_gradient_deg_per_g, -20.0, 20.0))
      return false;
  }
  if (!ctx.ok()) return false;
  // [truth.vehicle], [truth.wheel], [truth.tire]
  if (const toml::table* t = get_table(ctx, root, "", "truth")) {
    for (const auto& [sk, sv] : *t) {
      const std::string section(sk.str());
      const std::string sp = "truth." + section;
      const auto* st = sv.as_table();
      if (st == nullptr) return ctx.fail(sp, "expected a table ([truth.vehicle], [truth.wheel], [truth.tire])");
      for (const auto& [k, v] : *st) {
        const std::string key(k.str());
        if (section == "tire" && key == "cornering_stiffness_scale") {
          if (!get_number(ctx, *st, sp, "cornering_stiffness_scale", sc.cornering_stiffness_scale,
                          0.1, 10.0))
            return false;
          continue;
        }
        // Relative truth errors (the estimator's vehicle file stays as it is).
        static const std::pair<const char*, double Scenario::*> kScales[] = {
            {"mass_scale", &Scenario::mass_scale},
            {"yaw_inertia_scale", &Scenario::yaw_inertia_scale},
            {"cg_to_front_axle_scale", &Scenario::cg_to_front_axle_scale},
            {"steering_ratio_scale", &Scenario::steering_ratio_scale}};
        bool scaled = false;
        for (const auto& ks : kScales) {
          if (section == "vehicle" && key == ks.first) {
            if (!get_number(ctx, *st, sp, ks.first, sc.*(ks.second), 0.1, 10.0)) return false;
            scaled = true;
          }
        }
        if (scaled) continue;
        const std::string full = section + "." + key;
        const OverrideKey* ok = find_override(full);
        if (ok == nullptr) {
          ctx.use(sp + "." + key);
          return ctx.fail(sp + "." + key, "not a vehicle-file value the truth can override");
        }
        double value = 0.0;
        if (!get_number(ctx, *st, sp, key.c_str(), value, ok->lo, ok->hi, ok->lo == 0.0))
          return false;
        sc.truth_overrides.push_back({full, value});
      }
    }
  }
  if (!ctx.ok()) return false;
  // [road]
  if (const toml::table* t = get_table(ctx, root, "", "road")) {
    const std::string p = "road";
    if (!get_number(ctx, *t, p, "mu", sc.road.mu, 0.0, 2.0, true)) return false;
    std::string basis = "time";
    if (!get_string(ctx, *t, p, "basis", basis)) return false;
    if (basis == "distance") {
      sc.road.distance_basis = true;
    } else if (basis != "time") {
      return ctx.fail("road.basis", "expected \"time\" or \"distance\"");
    }
    if (!get_number(ctx, *t, p, "transition", sc.road.transition, 0.0, 1000.0)) return false;
    double bank_deg = 0.0;
    double grade_pct = 0.0;
    if (!get_number(ctx, *t, p, "bank", bank_deg, -30.0, 30.0) ||
        !get_number(ctx, *t, p, "grade", grade_pct, -30.0, 30.0))
      return false;
    sc.road.bank_rad = bank_deg * 0.017453292519943295;
    sc.road.grade_rad = std::atan(grade_pct / 100.0);
    if (const toml::node* n = node_of(ctx, *t, p, "steps")) {
      const auto* arr = n->as_array();
      if (arr == nullptr) return ctx.fail("road.steps", "expected [[from, mu], ...]");
      for (const auto& e : *arr) {
        const auto* a = e.as_array();
        double from = 0.0;
        double mu = 0.0;
        if (a == nullptr || a->size() != 2 || !as_number(*a->get(0), from) ||
            !as_number(*a->get(1), mu) || !(mu > 0.0 && mu <= 2.0) || !std::isfinite(from))
          return ctx.fail("road.steps", "expected [[from, mu], ...] with 0 < mu <= 2");
        sc.road.steps.emplace_back(from, mu);
      }
    }
    if (const toml::node* n = node_of(ctx, *t, p, "patches")) {
      const auto* arr = n->as_array();
      if (arr == nullptr) return ctx.fail("road.patches", "expected [[from, to, mu], ...]");
      for (const auto& e : *arr) {
        const auto* a = e.as_array();
        std::array<double, 3> v{};
        if (a == nullptr || a->size() != 3 || !as_number(*a->get(0), v[0]) ||
            !as_number(*a->get(1), v[1]) || !as_number(*a->get(2), v[2]) || !(v[1] > v[0]) ||
            !(v[2] > 0.0 && v[2] <= 2.0))
          return ctx.fail("road.patches", "expected [[from, to, mu], ...] with to > from, 0 < mu <= 2");
        sc.road.patches.push_back(v);
      }
    }
  }
  if (!ctx.ok()) return false;
  // [steering]
  if (!read_profile(ctx, root, "", "steering", sc.steering_rad, {{"deg", kDeg}, {"rad", 1.0}}))
    return false;
  if (const toml::table* t = get_table(ctx, root, "", "steering")) {
    std::string ref = "steering_wheel";
    if (!get_string(ctx, *t, "steering", "reference", ref)) return false;
    if (ref == "road_wheel") {
      sc.steering_road_wheel = true;
    } else if (ref != "steering_wheel") {
      return ctx.fail("steering.reference", "expected \"steering_wheel\" or \"road_wheel\"");
    }
  }
  // [drive]
  if (const toml::table* t = get_table(ctx, root, "", "drive")) {
    const std::string p = "drive";
    std::string mode = "torque";
    if (!get_string(ctx, *t, p, "mode", mode)) return false;
    if (mode == "speed") {
      sc.drive.mode = DriveMode::Speed;
    } else if (mode == "torque") {
      sc.drive.mode = DriveMode::Torque;
    } else {
      return ctx.fail("drive.mode", "expected \"speed\" or \"torque\"");
    }
    DriveConfig& d = sc.drive;
    if (!get_number(ctx, *t, p, "front_share", d.front_share, 0.0, 1.0) ||
        !get_number(ctx, *t, p, "max_torque", d.max_torque_nm, 0.0, 1e4, true) ||
        !get_number(ctx, *t, p, "kp", d.kp_per_s, 0.0, 100.0) ||
        !get_number(ctx, *t, p, "ki", d.ki_per_s2, 0.0, 100.0))
      return false;
    if (!read_profile(ctx, *t, p, "speed", d.speed_mps, {{"mps", 1.0}, {"kmh", 1.0 / 3.6}}) ||
        !read_profile(ctx, *t, p, "torque", d.torque_all_nm) ||
        !read_profile(ctx, *t, p, "torque_front", d.torque_front_nm) ||
        !read_profile(ctx, *t, p, "torque_rear", d.torque_rear_nm))
      return false;
    if (d.mode == DriveMode::Speed && d.speed_mps.empty())
      return ctx.fail("drive.speed", "mode \"speed\" needs a speed profile");
    if (d.mode == DriveMode::Torque && !d.speed_mps.empty())
      return ctx.fail("drive.speed", "a speed profile needs mode = \"speed\"");
    if (d.mode == DriveMode::Speed &&
        !(d.torque_all_nm.empty() && d.torque_front_nm.empty() && d.torque_rear_nm.empty()))
      return ctx.fail("drive.torque", "torque profiles need mode = \"torque\"");
  }
  if (!ctx.ok()) return false;
  // [yaw_moment]
  if (!read_profile(ctx, root, "", "yaw_moment", sc.yaw_moment_nm)) return false;
  // [sensors]
  if (const toml::table* t = get_table(ctx, root, "", "sensors")) {
    const std::string p = "sensors";
    SensorConfig& s = sc.sensors;
    if (!get_number(ctx, *t, p, "jitter", s.jitter_s, 0.0, 0.004)) return false;
    if (!get_bool(ctx, *t, p, "ground_speed", s.ground_speed) ||
        !get_bool(ctx, *t, p, "wheel_speeds", s.wheel_speeds) ||
        !get_bool(ctx, *t, p, "motor_currents", s.motor_currents))
      return false;
    for (const auto& [k, v] : *t) {
      const std::string key(k.str());
      if (!v.is_table()) continue;  // scalars read above; unknown ones reported later
      const toml::table& st = *v.as_table();
      const std::string sp = p + "." + key;
      if (key == "phase") {
        for (std::size_t i = 0; i < kFrameCount; ++i) {
          double ph = -1.0;
          if (!get_number(ctx, st, sp, kFrameNames.name[i], ph, 0.0, 0.01)) return false;
          if (ph >= 0.0) s.phase_s[i] = ph;
        }
        continue;
      }
      if (key == "latency") {
        // Up to 0.2 s: far beyond any CAN sender's delay, and it bounds the history kept.
        for (std::size_t i = 0; i < kFrameCount; ++i) {
          if (!get_number(ctx, st, sp, kFrameNames.name[i], s.latency_s[i], 0.0, 0.2)) return false;
        }
        continue;
      }
      std::vector<Signal> sigs;
      if (!signals_from_name(key, sigs)) {
        ctx.use(sp);
        return ctx.fail(sp, "unknown sensor signal");
      }
      for (Signal sig : sigs) {
        SensorChannel& ch = s.channels[static_cast<std::size_t>(sig)];
        if (!get_number(ctx, st, sp, "noise", ch.noise_std, 0.0, 1e3) ||
            !get_number(ctx, st, sp, "bias", ch.bias, -1e3, 1e3) ||
            !get_number(ctx, st, sp, "resolution", ch.resolution, 0.0, 1e3) ||
            !get_number(ctx, st, sp, "scale", ch.scale, 0.5, 2.0))
          return false;
      }
    }
  }
  if (!ctx.ok()) return false;
  // [[faults]]
  if (const toml::node* n = node_of(ctx, root, "", "faults")) {
    const auto* arr = n->as_array();
    if (arr == nullptr || (!arr->empty() && !arr->is_array_of_tables()))
      return ctx.fail("faults", "expected [[faults]] tables");
    for (std::size_t i = 0; i < arr->size(); ++i) {
      const toml::table& ft = *arr->get(i)->as_table();
      const std::string fp = "faults[" + std::to_string(i) + "]";
      Fault f;
      std::string type;
      if (!get_string(ctx, ft, fp, "type", type, true)) return false;
      static const std::pair<const char*, FaultType> kTypes[] = {
          {"dropout", FaultType::Dropout},           {"bad_crc", FaultType::BadCrc},
          {"bad_dlc", FaultType::BadDlc},           {"stuck_counter", FaultType::StuckCounter},
          {"bias", FaultType::Bias},                 {"invalid", FaultType::Invalid}};
      bool known = false;
      for (const auto& kt : kTypes) {
        if (type == kt.first) {
          f.type = kt.second;
          known = true;
        }
      }
      if (!known)
        return ctx.fail(fp + ".type",
                        "unknown fault '" + type +
                            "' (dropout, bad_crc, bad_dlc, stuck_counter, bias, invalid)");
      if (!get_number(ctx, ft, fp, "start", f.start_s, 0.0, 1e6)) return false;
      double end = inf;
      if (!get_number(ctx, ft, fp, "end", end, 0.0, 1e6)) return false;
      f.end_s = end;
      if (f.end_s <= f.start_s) return ctx.fail(fp + ".end", "end must be after start");
      std::vector<std::string> frame_names;
      std::vector<std::string> signal_names;
      const bool frame_fault = f.type == FaultType::Dropout || f.type == FaultType::BadCrc ||
                               f.type == FaultType::BadDlc || f.type == FaultType::StuckCounter;
      if (frame_fault || f.type == FaultType::Invalid) {
        if (!get_names(ctx, ft, fp, "frame", frame_names)) return false;
      }
      if (!frame_fault) {
        if (!get_names(ctx, ft, fp, "signal", signal_names)) return false;
      }
      for (const auto& fn : frame_names) {
        if (!frames_from_name(fn, f.frames)) return ctx.fail(fp + ".frame", "unknown frame '" + fn + "'");
      }
      for (const auto& sn : signal_names) {
        if (!signals_from_name(sn, f.signals)) return ctx.fail(fp + ".signal", "unknown signal '" + sn + "'");
      }
      if (frame_fault && f.frames.empty()) return ctx.fail(fp + ".frame", "missing required key");
      if (!frame_fault && f.frames.empty() && f.signals.empty())
        return ctx.fail(fp + ".signal", "missing required key (signal or frame)");
      if (f.type == FaultType::Bias) {
        if (ft.get("value") == nullptr) return ctx.fail(fp + ".value", "missing required key");
        if (!get_number(ctx, ft, fp, "value", f.value, -1e3, 1e3)) return false;
      }
      if (f.type == FaultType::BadCrc || f.type == FaultType::BadDlc) {
        double every = 1.0;
        if (!get_number(ctx, ft, fp, "every", every, 1.0, 1e6)) return false;
        if (every != std::floor(every)) return ctx.fail(fp + ".every", "expected an integer");
        f.every = static_cast<std::uint32_t>(every);
      }
      if (f.type == FaultType::Dropout) {
        std::optional<bool> hold;
        if (!get_bool(ctx, ft, fp, "hold_counter", hold)) return false;
        f.hold_counter = hold.value_or(false);
      }
      sc.faults.push_back(f);
    }
  }
  if (!ctx.ok()) return false;
  check_unknown(ctx, root, "");
  return ctx.ok();
}

}  // namespace

std::string scenario_dir() {
  if (const char* env = std::getenv("BETAMU_SCENARIO_DIR")) {
    if (env[0] != '\0') return env;
  }
  return betamu::config::data_dir() + "/scenarios";
}

std::vector<std::string> list_scenarios() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(scenario_dir(), ec)) {
    if (e.is_regular_file() && e.path().extension() == ".toml") {
      names.push_back(e.path().stem().string());
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool load_scenario(const std::string& name_or_path, Scenario& out, std::string& error) {
  std::string path = name_or_path;
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 &&
                        name_or_path.compare(name_or_path.size() - 5, 5, ".toml") == 0);
  if (!is_path) {
    path = scenario_dir() + "/" + name_or_path + ".toml";
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      error = "no scenario '" + name_or_path + "' (" + path + " does not exist); see --list";
      return false;
    }
  }
  toml::table root;
  if (!load_merged(path, root, error, 0)) return false;
  Scenario sc;
  sc.path = path;
  sc.name = fs::path(path).stem().string();
  Ctx ctx(path);
  if (!read_scenario(ctx, root, sc)) {
    error = ctx.error();
    return false;
  }
  out = std::move(sc);
  return true;
}

bool make_truth(const Params& vehicle, const Scenario& sc, TruthVehicle& out, std::string& error) {
  TruthVehicle v = truth_from_params(vehicle);
  for (const auto& o : sc.truth_overrides) {
    const OverrideKey* k = find_override(o.key);
    if (k == nullptr) {
      error = sc.path + ": truth." + o.key + ": not a vehicle-file value the truth can override";
      return false;
    }
    v.*(k->member) = o.value;
  }
  if (sc.mass_scale != 1.0) v.mass_kg *= sc.mass_scale;
  if (sc.yaw_inertia_scale != 1.0) v.yaw_inertia_kgm2 *= sc.yaw_inertia_scale;
  if (sc.steering_ratio_scale != 1.0) v.steering_ratio *= sc.steering_ratio_scale;
  if (sc.cg_to_front_axle_scale != 1.0) {
    const double l = v.wheelbase_m();
    v.lf_m *= sc.cg_to_front_axle_scale;
    if (!(v.lf_m > 0.0 && v.lf_m < l)) {
      error = sc.path + ": truth.vehicle.cg_to_front_axle_scale: puts the CG outside the wheelbase";
      return false;
    }
    v.lr_m = l - v.lf_m;
  }
  v.cornering_stiffness_front_n_per_rad *= sc.cornering_stiffness_scale;
  v.cornering_stiffness_rear_n_per_rad *= sc.cornering_stiffness_scale;
  v.chassis = sc.chassis;
  v.tire = sc.tire;
  out = v;
  return true;
}

}  // namespace betamu::sim
