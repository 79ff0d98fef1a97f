#pragma once
// Scene files: everything about a dam-break scene that is data rather than composition (tank,
// water column, obstacles, gauges, sensors, fluid properties, resolution, run length, output
// rates), read from TOML with toml++. Unknown keys are errors; every error names the key, the
// value and what was expected. docs/dambreak.md lists every key.
#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

namespace dambreak {

/// A rejected scene file; what() names the file, the key, the value and what is allowed.
class scene_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using Point = std::array<double, 3>;

struct Obstacle {
  Point min{}, max{};  // a box standing on the floor [m]
};

struct Gauge {
  std::string name;
  double x = 0, y = 0;  // a vertical line through the tank [m]
};

struct Sensor {
  std::string name;
  Point position{};          // on a wall or obstacle face [m]
  Point normal{};            // unit normal pointing into the water
  double face_diameter = 0;  // transducer face [m] read as an area mean; 0: the point
};

/// A dam-break scene: an open-top tank with dynamic-boundary walls, a column of water at rest,
/// boxes on the floor, and probes. Coordinates: x along the tank, y across, z up, the tank
/// spanning [0, size].
struct Scene {
  std::string file;  // where it was read from
  std::string name;
  Point tank{};
  int wall_layers = 2;
  double wall_height = 0;  // top of the walls' particles [m]; 0 (not given): the tank's height
  Point water_min{}, water_max{};
  std::vector<Obstacle> obstacles;
  double rho0 = 1000, g = 9.81, c0 = 0, nu = 1e-6;
  double dx = 0.04, t_end = 1.5, sample_every = 0.002, vtk_every = 0;
  double sensor_window = 0;  // pressure sensors' time window [s]; 0: instantaneous readings
  std::vector<Gauge> gauges;
  std::vector<Sensor> sensors;
  std::string measured_file;                  // absolute path, or "" for none
  std::vector<std::string> measured_columns;  // probe names, in the file's order after t

  double water_depth() const { return water_max[2] - water_min[2]; }
  /// How high the walls' particles are built: wall_height, or the tank's height without one.
  double wall_top() const { return wall_height > 0 ? wall_height : tank[2]; }
  /// c0 as given, or 10 sqrt(g H) (H the still-water depth) when the file says 0.
  double sound_speed() const { return c0 > 0 ? c0 : 10 * std::sqrt(g * water_depth()); }

  /// Whether the scene is its own mirror image about the plane y = tank[1] / 2 (then --half
  /// may model one side); probes may lie on either side.
  bool symmetric_about_mid_width() const {
    const double w = tank[1];
    auto mirrored = [&](double lo, double hi, double lo2, double hi2) {
      return std::abs(lo - (w - hi2)) < 1e-9 && std::abs(hi - (w - lo2)) < 1e-9;
    };
    if (!mirrored(water_min[1], water_max[1], water_min[1], water_max[1])) return false;
    for (const auto& o : obstacles) {
      bool has_mirror = false;
      for (const auto& m : obstacles) {
        has_mirror =
            has_mirror || (mirrored(o.min[1], o.max[1], m.min[1], m.max[1]) &&
                           o.min[0] == m.min[0] && o.max[0] == m.max[0] && o.max[2] == m.max[2]);
      }
      if (!has_mirror) return false;
    }
    return true;
  }

  /// Every value, in one canonical text (a checkpoint must match it).
  std::string canonical() const {
    std::ostringstream os;
    os.precision(17);
    auto pt = [&](const Point& p) { os << p[0] << ' ' << p[1] << ' ' << p[2] << ';'; };
    os << "tank ";
    pt(tank);
    os << "layers " << wall_layers;
    // (only when given, so that checkpoints of scenes without one still match)
    if (wall_height > 0) os << " wall_height " << wall_height;
    os << "; water ";
    pt(water_min);
    pt(water_max);
    for (const auto& o : obstacles) {
      os << "obstacle ";
      pt(o.min);
      pt(o.max);
    }
    os << "fluid " << rho0 << ' ' << g << ' ' << c0 << ' ' << nu << "; run " << dx << ' ' << t_end
       << ' ' << sample_every << ' ' << vtk_every;
    if (sensor_window > 0) os << " sensor_window " << sensor_window;
    os << ';';
    for (const auto& gg : gauges) os << "gauge " << gg.name << ' ' << gg.x << ' ' << gg.y << ';';
    for (const auto& s : sensors) {
      os << "sensor " << s.name << ' ';
      pt(s.position);
      pt(s.normal);
      if (s.face_diameter > 0) os << "face " << s.face_diameter << ';';
    }
    // The measured file only enters the metrics, so --measured may point elsewhere on resume.
    os << "measured";
    for (const auto& c : measured_columns) os << ' ' << c;
    return os.str();
  }
};

namespace detail {

/// Reads one table of a scene file, keeping track of the keys used so the rest are errors.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string prefix, std::string file)
      : table_(table), prefix_(std::move(prefix)), file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& value,
                         const std::string& expected) const {
    throw scene_error("scene " + file_ + ": " + prefix_ + key + " = " + value + ": " + expected);
  }

  const toml::node* get(const std::string& key, bool required) {
    used_.insert(key);
    const toml::node* n = table_.get(key);
    if (!n && required) fail(key, "(missing)", "is required");
    return n;
  }

  /// A value as the file wrote it, numbers in %g.
  static std::string show(const toml::node& n) {
    if (const auto* a = n.as_array()) {
      std::string out = "[";
      for (std::size_t k = 0; k < a->size(); ++k) out += (k ? ", " : "") + show((*a)[k]);
      return out + "]";
    }
    if (n.is_table()) return "{...}";
    if (const auto v = n.value_exact<std::string>()) return "\"" + *v + "\"";
    if (const auto v = n.value_exact<bool>()) return *v ? "true" : "false";
    if (n.is_number()) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%g", *n.value<double>());
      return buf;
    }
    std::ostringstream os;
    n.visit([&](const auto& v) { os << v; });
    return os.str();
  }

  double number(const std::string& key, double fallback, bool required, double lo, double hi,
                bool open_lo, const std::string& expected) {
    const toml::node* n = get(key, required);
    if (!n) return fallback;
    const auto v = n->value<double>();
    if (!n->is_number() || !v || !std::isfinite(*v) || *v < lo || *v > hi ||
        (open_lo && *v == lo)) {
      fail(key, show(*n), expected);
    }
    return *v;
  }

  int integer(const std::string& key, int fallback, int lo, int hi, const std::string& expected) {
    const toml::node* n = get(key, false);
    if (!n) return fallback;
    const auto v = n->value_exact<int64_t>();
    if (!v || *v < lo || *v > hi) fail(key, show(*n), expected);
    return int(*v);
  }

  std::string text(const std::string& key, bool required, const std::string& fallback = "") {
    const toml::node* n = get(key, required);
    if (!n) return fallback;
    const auto v = n->value_exact<std::string>();
    if (!v || v->empty()) fail(key, show(*n), "must be a non-empty string");
    return *v;
  }

  Point point(const std::string& key, const std::string& expected) {
    const toml::node* n = get(key, true);
    const toml::array* a = n->as_array();
    Point p{};
    if (!a || a->size() != 3) fail(key, show(*n), expected);
    for (std::size_t k = 0; k < 3; ++k) {
      const auto v = (*a)[k].value<double>();
      if (!(*a)[k].is_number() || !v || !std::isfinite(*v)) fail(key, show(*n), expected);
      p[k] = *v;
    }
    return p;
  }

  const toml::table& sub_table(const std::string& key, bool required, const toml::table& empty) {
    const toml::node* n = get(key, required);
    if (!n) return empty;
    if (!n->is_table()) fail(key, show(*n), "must be a table [" + prefix_ + key + "]");
    return *n->as_table();
  }

  const toml::array* array_of_tables(const std::string& key) {
    const toml::node* n = get(key, false);
    if (!n) return nullptr;
    if (!n->is_array_of_tables()) fail(key, show(*n), "must be tables [[" + key + "]]");
    return n->as_array();
  }

  /// Every key the reader did not ask for is an error.
  void no_other_keys() const {
    for (const auto& [key, node] : table_) {
      if (!used_.count(std::string(key.str()))) {
        fail(std::string(key.str()), show(node), "unknown key (see docs/dambreak.md, scene files)");
      }
    }
  }

 private:
  const toml::table& table_;
  std::string prefix_, file_;
  std::set<std::string> used_;
};

}  // namespace detail

/// Reads and checks a scene given as TOML text; path names it in messages and anchors
/// [measured] file, which is relative to the scene file.
inline Scene parse_scene(std::string_view text, const std::string& path) {
  toml::table root;
  try {
    root = toml::parse(text, std::string_view(path));
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "scene " << path << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
       << e.description();
    throw scene_error(os.str());
  } catch (const std::exception& e) {
    throw scene_error("scene " + path + ": cannot read (" + e.what() + ")");
  }
  Scene s;
  s.file = path;
  const toml::table empty;
  detail::TableReader top(root, "", path);
  s.name = top.text("name", false, std::filesystem::path(path).stem().string());

  {
    detail::TableReader t(top.sub_table("tank", true, empty), "tank.", path);
    s.tank = t.point("size", "must be [length, width, height], 3 numbers in metres");
    for (int k = 0; k < 3; ++k) {
      if (!(s.tank[std::size_t(k)] > 0 && s.tank[std::size_t(k)] <= 100)) {
        t.fail("size", std::to_string(s.tank[std::size_t(k)]), "each extent must be in (0, 100] m");
      }
    }
    s.wall_layers = t.integer("wall_layers", 2, 1, 10, "must be an integer in 1..10");
    s.wall_height =
        t.number("wall_height", 0, false, 0, s.tank[2], true, "must be in (0, tank.size[2]] m");
    t.no_other_keys();
  }
  auto inside_tank = [&](const Point& p) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (p[k] < -1e-12 || p[k] > s.tank[k] + 1e-12) return false;
    }
    return true;
  };
  auto show_point = [](const Point& p) {
    std::ostringstream os;
    os << "[" << p[0] << ", " << p[1] << ", " << p[2] << "]";
    return os.str();
  };
  auto check_box = [&](detail::TableReader& t, const Point& lo, const Point& hi) {
    if (!inside_tank(lo)) t.fail("min", show_point(lo), "must lie inside the tank [0, tank.size]");
    if (!inside_tank(hi)) t.fail("max", show_point(hi), "must lie inside the tank [0, tank.size]");
    for (std::size_t k = 0; k < 3; ++k) {
      if (!(hi[k] > lo[k])) t.fail("max", show_point(hi), "must exceed min along every axis");
    }
  };
  // A box [min, max] inside the tank, standing on its floor (min z = 0).
  auto floor_box = [&](detail::TableReader& t, const std::string& why) {
    const Point lo = t.point("min", "must be [x, y, z], 3 numbers in metres");
    const Point hi = t.point("max", "must be [x, y, z], 3 numbers in metres");
    check_box(t, lo, hi);
    if (lo[2] != 0) t.fail("min", show_point(lo), "z must be 0 (" + why + ")");
    return std::pair{lo, hi};
  };
  {
    detail::TableReader t(top.sub_table("water", true, empty), "water.", path);
    std::tie(s.water_min, s.water_max) = floor_box(t, "water stands on the floor");
    t.no_other_keys();
  }
  if (s.wall_height > 0 && !(s.wall_height > s.water_max[2])) {
    std::ostringstream os;
    os << "scene " << path << ": tank.wall_height = " << s.wall_height
       << ": must be above the water's top, water.max[2] = " << s.water_max[2] << " m";
    throw scene_error(os.str());
  }
  if (const toml::array* obstacles = top.array_of_tables("obstacle")) {
    for (std::size_t k = 0; k < obstacles->size(); ++k) {
      detail::TableReader t(*(*obstacles)[k].as_table(), "obstacle[" + std::to_string(k) + "].",
                            path);
      Obstacle o;
      std::tie(o.min, o.max) = floor_box(t, "obstacles stand on the floor");
      t.no_other_keys();
      s.obstacles.push_back(o);
    }
  }
  {
    detail::TableReader t(top.sub_table("fluid", false, empty), "fluid.", path);
    s.rho0 = t.number("density", 1000, false, 1, 1e5, false, "must be in [1, 1e5] kg/m^3");
    s.g = t.number("gravity", 9.81, false, 0, 1000, true,
                   "must be in (0, 1000] m/s^2 (acts along -z)");
    s.c0 = t.number("sound_speed", 0, false, 0, 1e5, false,
                    "must be 0 (10 sqrt(g H)) or a speed in (0, 1e5] m/s");
    s.nu = t.number("kinematic_viscosity", 1e-6, false, 0, 1, false, "must be in [0, 1] m^2/s");
    t.no_other_keys();
  }
  {
    detail::TableReader t(top.sub_table("run", false, empty), "run.", path);
    s.dx = t.number("dx", 0.04, false, 0.005, 0.2, false, "must be a spacing in [0.005, 0.2] m");
    s.t_end = t.number("t_end", 1.5, false, 0, 20, true, "must be in (0, 20] s");
    s.sample_every =
        t.number("sample_every", 0.002, false, 0, 0.01, true, "must be in (0, 0.01] s");
    s.vtk_every = t.number("vtk_every", 0, false, 0, 20, false, "must be in [0, 20] s; 0 = none");
    s.sensor_window = t.number("sensor_window", 0, false, 0, 0.1, false,
                               "must be in [0, 0.1] s; 0 = instantaneous readings");
    t.no_other_keys();
  }
  std::set<std::string> names;
  auto new_name = [&](detail::TableReader& t) {
    const std::string name = t.text("name", true);
    if (!names.insert(name).second) t.fail("name", name, "must be unique among gauges and sensors");
    return name;
  };
  if (const toml::array* gauges = top.array_of_tables("gauge")) {
    for (std::size_t k = 0; k < gauges->size(); ++k) {
      detail::TableReader t(*(*gauges)[k].as_table(), "gauge[" + std::to_string(k) + "].", path);
      Gauge gg;
      gg.name = new_name(t);
      gg.x = t.number("x", 0, true, 0, s.tank[0], false, "must lie in the tank, [0, tank.size[0]]");
      gg.y = t.number("y", 0, true, 0, s.tank[1], false, "must lie in the tank, [0, tank.size[1]]");
      t.no_other_keys();
      s.gauges.push_back(gg);
    }
  }
  if (const toml::array* sensors = top.array_of_tables("sensor")) {
    for (std::size_t k = 0; k < sensors->size(); ++k) {
      detail::TableReader t(*(*sensors)[k].as_table(), "sensor[" + std::to_string(k) + "].", path);
      Sensor sn;
      sn.name = new_name(t);
      sn.position = t.point("position", "must be [x, y, z], 3 numbers in metres");
      if (!inside_tank(sn.position)) {
        t.fail("position", show_point(sn.position), "must lie inside the tank [0, tank.size]");
      }
      sn.normal = t.point("normal", "must be [nx, ny, nz], a direction into the water");
      const double len = std::sqrt(sn.normal[0] * sn.normal[0] + sn.normal[1] * sn.normal[1] +
                                   sn.normal[2] * sn.normal[2]);
      if (!(len > 0)) t.fail("normal", show_point(sn.normal), "must not be zero");
      for (auto& c : sn.normal) c /= len;
      sn.face_diameter = t.number("face_diameter", 0, false, 0, 0.05, false,
                                  "must be a diameter in [0, 0.05] m (0: the point)");
      t.no_other_keys();
      s.sensors.push_back(sn);
    }
  }
  if (s.gauges.empty() && s.sensors.empty()) {
    top.fail("gauge", "(none)", "a scene needs at least one [[gauge]] or [[sensor]]");
  }
  {
    detail::TableReader t(top.sub_table("measured", false, empty), "measured.", path);
    const std::string file = t.text("file", false);
    if (!file.empty()) {
      const auto p = std::filesystem::path(path).parent_path() / file;
      if (!std::ifstream(p))
        t.fail("file", file, "cannot be read (paths are relative to the scene file)");
      s.measured_file = std::filesystem::absolute(p).lexically_normal().string();
      const toml::node* cols = t.get("columns", true);
      const toml::array* a = cols->as_array();
      if (!a || a->empty())
        t.fail("columns", detail::TableReader::show(*cols), "must list probe names");
      for (const auto& c : *a) {
        const auto name = c.value_exact<std::string>();
        if (!name || !names.count(*name)) {
          t.fail("columns", detail::TableReader::show(c),
                 "must name a gauge or sensor of this scene");
        }
        s.measured_columns.push_back(*name);
      }
    }
    t.no_other_keys();
  }
  top.no_other_keys();
  return s;
}

/// Reads and checks a scene file.
inline Scene read_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw scene_error("scene " + path + ": cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw scene_error("scene " + path + ": cannot read the file");
  return parse_scene(text.str(), path);
}

}  // namespace dambreak
