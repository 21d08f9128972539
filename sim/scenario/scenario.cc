// Scenario JSON parsing, validation and serialisation (schema: sim/scenarios/README.md).
#include "sim/scenario/scenario.h"

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string_view>

#include <nlohmann/json.hpp>

namespace youbot::sim {
namespace {

using nlohmann::json;

// Bounds that keep hostile documents from producing absurd worlds.
constexpr double kMaxCoordinate = 100.0;  // m, any x or y
constexpr size_t kMaxWalls = 2000;
constexpr size_t kMaxObjects = 200;
constexpr size_t kMaxNameLength = 64;
constexpr int kMaxNesting = 32;

// Thrown inside this file only; the public functions turn it into ScenarioResult::error.
struct FieldError {
  std::string path;
  std::string message;
};

[[noreturn]] void Fail(const std::string& path, const std::string& message) {
  throw FieldError{path, message};
}

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}
std::string Index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string FormatNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

const char* TypeName(const json& v) {
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

// Keys starting with '_' are comments and ignored; any other key must be known.
void CheckKeys(const json& obj, const std::string& path,
               std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, value] : obj.items()) {
    if (!key.empty() && key[0] == '_') continue;
    bool known = false;
    for (std::string_view a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      Fail(Join(path, key), "unknown field (allowed: " + list + ")");
    }
  }
}

const json& RequireObject(const json& v, const std::string& path) {
  if (!v.is_object()) Fail(path, std::string("expected an object, got ") + TypeName(v));
  return v;
}

const json* Find(const json& obj, const char* key) {
  auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

const json& Require(const json& obj, const char* key, const std::string& path) {
  const json* v = Find(obj, key);
  if (!v) Fail(Join(path, key), "missing required field");
  return *v;
}

double Number(const json& v, const std::string& path, double lo, double hi,
              bool lo_exclusive = false) {
  if (!v.is_number()) Fail(path, std::string("expected a number, got ") + TypeName(v));
  const double x = v.get<double>();
  const std::string range = std::string(lo_exclusive ? "(" : "[") + FormatNumber(lo) + ", " +
                            FormatNumber(hi) + "]";
  if (!std::isfinite(x)) Fail(path, "expected a finite number in " + range);
  if (x < lo || x > hi || (lo_exclusive && x == lo)) {
    Fail(path, "expected a number in " + range + ", got " + FormatNumber(x));
  }
  return x;
}

template <int N>
Eigen::Matrix<double, N, 1> Vector(const json& v, const std::string& path, double lo, double hi,
                                   bool lo_exclusive = false) {
  const std::string expect = "expected an array of " + std::to_string(N) + " numbers";
  if (!v.is_array() || v.size() != static_cast<size_t>(N)) {
    Fail(path, expect + ", got " +
                   (v.is_array() ? "an array of " + std::to_string(v.size()) : TypeName(v)));
  }
  Eigen::Matrix<double, N, 1> out;
  for (int i = 0; i < N; ++i) {
    out[i] = Number(v[static_cast<size_t>(i)], Index(path, static_cast<size_t>(i)), lo, hi,
                    lo_exclusive);
  }
  return out;
}

std::string String(const json& v, const std::string& path) {
  if (!v.is_string()) Fail(path, std::string("expected a string, got ") + TypeName(v));
  return v.get<std::string>();
}

// Names end up in MJCF attributes: keep them to a safe character set.
std::string Name(const json& v, const std::string& path) {
  std::string s = String(v, path);
  if (s.empty() || s.size() > kMaxNameLength) {
    Fail(path, "expected a name of 1 to " + std::to_string(kMaxNameLength) + " characters");
  }
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-' || c == '.';
    if (!ok) Fail(path, "names may contain only letters, digits, '_', '-' and '.'");
  }
  return s;
}

template <typename Enum>
Enum Choice(const json& v, const std::string& path,
            std::initializer_list<std::pair<std::string_view, Enum>> choices) {
  std::string list;
  for (const auto& c : choices) {
    if (!list.empty()) list.append(", ");
    list.push_back('"');
    list.append(c.first);
    list.push_back('"');
  }
  if (!v.is_string()) Fail(path, "expected one of " + list + ", got " + TypeName(v));
  const std::string s = v.get<std::string>();
  for (const auto& c : choices) {
    if (s == c.first) return c.second;
  }
  std::string message = "unknown value \"";
  message.append(s.substr(0, 40)).append("\" (expected one of ").append(list).append(")");
  Fail(path, message);
}

const json& Array(const json& v, const std::string& path, size_t min_size, size_t max_size) {
  if (!v.is_array()) Fail(path, std::string("expected an array, got ") + TypeName(v));
  if (v.size() < min_size || v.size() > max_size) {
    Fail(path, "expected " + std::to_string(min_size) + " to " + std::to_string(max_size) +
                   " entries, got " + std::to_string(v.size()));
  }
  return v;
}

constexpr std::pair<std::string_view, TableKind> kTableKinds[] = {
    {"empty", TableKind::kEmpty}, {"easy", TableKind::kEasy}, {"hard", TableKind::kHard}};
constexpr std::pair<std::string_view, ObjectShape> kShapes[] = {{"box", ObjectShape::kBox},
                                                                {"cylinder", ObjectShape::kCylinder}};
constexpr std::pair<std::string_view, LocalizationMode> kModes[] = {
    {"gps_always", LocalizationMode::kGpsAlways},
    {"gps_periodic", LocalizationMode::kGpsPeriodic},
    {"none", LocalizationMode::kNone}};

template <typename Enum, size_t N>
std::string_view Label(const std::pair<std::string_view, Enum> (&table)[N], Enum e) {
  for (const auto& c : table) {
    if (c.second == e) return c.first;
  }
  return table[0].first;
}

Wall ParseWall(const json& v, const std::string& path) {
  RequireObject(v, path);
  CheckKeys(v, path, {"start", "end", "thickness", "height"});
  Wall w;
  w.start = Vector<2>(Require(v, "start", path), Join(path, "start"), -kMaxCoordinate, kMaxCoordinate);
  w.end = Vector<2>(Require(v, "end", path), Join(path, "end"), -kMaxCoordinate, kMaxCoordinate);
  if (const json* t = Find(v, "thickness")) w.thickness = Number(*t, Join(path, "thickness"), 0.01, 2.0);
  if (const json* h = Find(v, "height")) w.height = Number(*h, Join(path, "height"), 0.05, 5.0);
  if ((w.end - w.start).norm() < 0.01) Fail(Join(path, "end"), "wall is shorter than 0.01 m");
  return w;
}

Table ParseTable(const json& v, const std::string& path) {
  RequireObject(v, path);
  CheckKeys(v, path, {"name", "center", "kind", "radius", "height"});
  Table t;
  t.name = Name(Require(v, "name", path), Join(path, "name"));
  t.center = Vector<2>(Require(v, "center", path), Join(path, "center"), -kMaxCoordinate, kMaxCoordinate);
  t.kind = Choice<TableKind>(Require(v, "kind", path), Join(path, "kind"),
                             {kTableKinds[0], kTableKinds[1], kTableKinds[2]});
  if (const json* r = Find(v, "radius")) t.radius = Number(*r, Join(path, "radius"), 0.1, 2.0);
  if (const json* h = Find(v, "height")) t.height = Number(*h, Join(path, "height"), 0.05, 1.5);
  return t;
}

Object ParseObject(const json& v, const std::string& path, size_t index) {
  RequireObject(v, path);
  CheckKeys(v, path, {"name", "shape", "size", "rgba", "position", "rpy", "table"});
  Object o;
  o.name = "object_" + std::to_string(index);
  if (const json* n = Find(v, "name")) o.name = Name(*n, Join(path, "name"));
  o.shape = Choice<ObjectShape>(Require(v, "shape", path), Join(path, "shape"), {kShapes[0], kShapes[1]});
  o.size = Vector<3>(Require(v, "size", path), Join(path, "size"), 0.005, 0.5);
  if (o.shape == ObjectShape::kCylinder && std::abs(o.size.x() - o.size.y()) > 1e-9) {
    Fail(Join(path, "size"), "a cylinder's size is (diameter, diameter, height): the first two must be equal");
  }
  if (const json* c = Find(v, "rgba")) {
    const Eigen::Vector4d rgba = Vector<4>(*c, Join(path, "rgba"), 0.0, 1.0);
    for (int i = 0; i < 4; ++i) o.rgba[static_cast<size_t>(i)] = static_cast<float>(rgba[i]);
  }
  o.position = Vector<3>(Require(v, "position", path), Join(path, "position"), -kMaxCoordinate, kMaxCoordinate);
  if (o.position.z() < 0.0 || o.position.z() > 5.0) {
    Fail(Join(path, "position[2]"), "expected a height in [0, 5], got " + FormatNumber(o.position.z()));
  }
  if (const json* r = Find(v, "rpy")) o.rpy = Vector<3>(*r, Join(path, "rpy"), -2 * M_PI, 2 * M_PI);
  o.table = Name(Require(v, "table", path), Join(path, "table"));
  return o;
}

Scenario ParseDocument(const json& doc) {
  RequireObject(doc, "(document)");
  CheckKeys(doc, "", {"version", "name", "walls", "tables", "objects", "robot_start", "localization", "noise"});
  Scenario s;
  if (const json* ver = Find(doc, "version")) {
    if (!ver->is_number_integer() || ver->get<int64_t>() != 1) Fail("version", "expected 1");
  }
  if (const json* n = Find(doc, "name")) {
    s.name = String(*n, "name");
    if (s.name.size() > 128) Fail("name", "expected at most 128 characters");
  }

  const json& walls = Array(Require(doc, "walls", ""), "walls", 1, kMaxWalls);
  for (size_t i = 0; i < walls.size(); ++i) s.walls.push_back(ParseWall(walls[i], Index("walls", i)));

  const json& tables = Require(doc, "tables", "");
  if (!tables.is_array()) Fail("tables", std::string("expected an array, got ") + TypeName(tables));
  if (tables.size() != 3) {
    Fail("tables", "expected exactly 3 tables (one empty, one easy, one hard), got " + std::to_string(tables.size()));
  }
  std::set<std::string> names;
  std::set<TableKind> kinds;
  for (size_t i = 0; i < tables.size(); ++i) {
    const std::string path = Index("tables", i);
    Table t = ParseTable(tables[i], path);
    if (!names.insert(t.name).second) Fail(Join(path, "name"), "duplicate name \"" + t.name + "\"");
    if (!kinds.insert(t.kind).second) {
      Fail(Join(path, "kind"), "duplicate kind \"" + std::string(Label(kTableKinds, t.kind)) +
                                   "\": one table of each kind is required");
    }
    for (size_t j = 0; j < s.tables.size(); ++j) {
      if ((t.center - s.tables[j].center).norm() < t.radius + s.tables[j].radius) {
        Fail(Join(path, "center"), "overlaps tables[" + std::to_string(j) + "]");
      }
    }
    s.tables.push_back(t);
  }

  if (const json* objects = Find(doc, "objects")) {
    Array(*objects, "objects", 0, kMaxObjects);
    for (size_t i = 0; i < objects->size(); ++i) {
      const std::string path = Index("objects", i);
      Object o = ParseObject((*objects)[i], path, i);
      if (!names.insert(o.name).second) Fail(Join(path, "name"), "duplicate name \"" + o.name + "\"");
      const Table* table = nullptr;
      for (const Table& t : s.tables) {
        if (t.name == o.table) table = &t;
      }
      if (!table) Fail(Join(path, "table"), "no table named \"" + o.table + "\"");
      if ((o.position.head<2>() - table->center).norm() > table->radius) {
        Fail(Join(path, "position"), "not above its table \"" + o.table + "\"");
      }
      if (o.position.z() < table->height) {
        Fail(Join(path, "position[2]"), "below the top of its table \"" + o.table + "\"");
      }
      s.objects.push_back(o);
    }
  }

  const std::string rs = "robot_start";
  const json& start = RequireObject(Require(doc, "robot_start", ""), rs);
  CheckKeys(start, rs, {"x", "y", "yaw"});
  s.robot_start.x() = Number(Require(start, "x", rs), Join(rs, "x"), -kMaxCoordinate, kMaxCoordinate);
  s.robot_start.y() = Number(Require(start, "y", rs), Join(rs, "y"), -kMaxCoordinate, kMaxCoordinate);
  if (const json* yaw = Find(start, "yaw")) s.robot_start.z() = Number(*yaw, Join(rs, "yaw"), -2 * M_PI, 2 * M_PI);

  if (const json* mode = Find(doc, "localization")) {
    s.localization = Choice<LocalizationMode>(*mode, "localization", {kModes[0], kModes[1], kModes[2]});
  }

  if (const json* noise = Find(doc, "noise")) {
    RequireObject(*noise, "noise");
    CheckKeys(*noise, "noise", {"lidar_range_stddev", "wheel_slip", "depth_stddev", "seed"});
    if (const json* v = Find(*noise, "lidar_range_stddev")) {
      s.noise.lidar_range_stddev = Number(*v, "noise.lidar_range_stddev", 0.0, 0.5);
    }
    if (const json* v = Find(*noise, "wheel_slip")) s.noise.wheel_slip = Number(*v, "noise.wheel_slip", 0.0, 0.5);
    if (const json* v = Find(*noise, "depth_stddev")) s.noise.depth_stddev = Number(*v, "noise.depth_stddev", 0.0, 0.5);
    if (const json* v = Find(*noise, "seed")) {
      if (!v->is_number_integer() || v->get<int64_t>() < 0 || v->get<int64_t>() > 0xffffffffLL) {
        Fail("noise.seed", "expected an integer in [0, 4294967295]");
      }
      s.noise.seed = static_cast<uint32_t>(v->get<int64_t>());
    }
  }
  return s;
}

// Rejects pathological nesting before the parser sees it.
bool NestingTooDeep(const std::string& text) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxNesting) return true;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return false;
}

// Re-parses a document that failed, following the path of keys and indices, to say where
// and why it failed (e.g. "walls[1].thickness: number overflow parsing '1e400'").
std::string DescribeSyntaxError(const std::string& text) {
  struct Frame {
    bool array = false;
    long index = -1;
    std::string key;
  };
  std::vector<Frame> stack;
  const auto path = [&stack]() {
    std::string p;
    for (size_t i = 0; i < stack.size(); ++i) {
      const Frame& f = stack[i];
      if (f.array) {
        // The innermost array fails on the element after the last one completed.
        const long index = i + 1 == stack.size() ? f.index + 1 : f.index;
        if (index >= 0) p += "[" + std::to_string(index) + "]";
      } else if (!f.key.empty()) {
        p += (p.empty() ? "" : ".") + f.key;
      }
    }
    return p.empty() ? std::string("(document)") : p;
  };
  const auto element = [&stack]() {
    if (!stack.empty() && stack.back().array) ++stack.back().index;
  };
  json::parser_callback_t track = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        element();
        stack.push_back(Frame{});
        break;
      case json::parse_event_t::array_start:
        element();
        stack.push_back(Frame{true, -1, {}});
        break;
      case json::parse_event_t::key:
        if (!stack.empty()) stack.back().key = parsed.is_string() ? parsed.get<std::string>() : "";
        break;
      case json::parse_event_t::value:
        element();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!stack.empty()) stack.pop_back();
        break;
    }
    return true;
  };
  try {
    const json parsed = json::parse(text, track);
    (void)parsed;
  } catch (const json::parse_error& e) {
    return path() + ": not valid JSON (byte " + std::to_string(e.byte) + ")";
  } catch (const json::exception& e) {
    std::string what = e.what();
    const size_t close = what.find("] ");
    if (close != std::string::npos) what = what.substr(close + 2);
    return path() + ": " + what;
  }
  return "(document): not valid JSON";
}

json Vec(const auto& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

}  // namespace

ScenarioResult ParseScenario(const std::string& json_text) {
  ScenarioResult result;
  try {
    if (json_text.size() > kMaxScenarioBytes) {
      result.error = "(document): larger than " + std::to_string(kMaxScenarioBytes) + " bytes";
      return result;
    }
    if (json_text.find_first_not_of(" \t\r\n") == std::string::npos) {
      result.error = "(document): empty";
      return result;
    }
    if (NestingTooDeep(json_text)) {
      result.error = "(document): nested deeper than " + std::to_string(kMaxNesting) + " levels";
      return result;
    }
    json doc = json::parse(json_text, nullptr, /*allow_exceptions=*/false);
    if (doc.is_discarded()) {
      result.error = DescribeSyntaxError(json_text);
      return result;
    }
    result.scenario = ParseDocument(doc);
  } catch (const FieldError& e) {
    result.scenario.reset();
    result.error = (e.path.empty() ? "(document)" : e.path) + ": " + e.message;
  } catch (const std::exception& e) {
    result.scenario.reset();
    result.error = std::string("(document): ") + e.what();
  } catch (...) {
    result.scenario.reset();
    result.error = "(document): unexpected error";
  }
  return result;
}

ScenarioResult LoadScenarioFile(const std::string& path) {
  ScenarioResult result;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      result.error = path + ": cannot open file";
      return result;
    }
    std::string text;
    char buf[65536];
    while (in.read(buf, sizeof(buf)) || in.gcount() > 0) {
      text.append(buf, static_cast<size_t>(in.gcount()));
      if (text.size() > kMaxScenarioBytes) {
        result.error = "(document): larger than " + std::to_string(kMaxScenarioBytes) + " bytes";
        return result;
      }
    }
    if (in.bad()) {
      result.error = path + ": read error";
      return result;
    }
    return ParseScenario(text);
  } catch (const std::exception& e) {
    result.error = path + ": " + e.what();
  } catch (...) {
    result.error = path + ": unexpected error";
  }
  return result;
}

std::string ScenarioToJson(const Scenario& s) {
  try {
    json doc;
    doc["version"] = 1;
    doc["name"] = s.name;
    json walls = json::array();
    for (const Wall& w : s.walls) {
      walls.push_back({{"start", Vec(w.start)}, {"end", Vec(w.end)}, {"thickness", w.thickness},
                       {"height", w.height}});
    }
    doc["walls"] = walls;
    json tables = json::array();
    for (const Table& t : s.tables) {
      tables.push_back({{"name", t.name}, {"center", Vec(t.center)},
                        {"kind", std::string(Label(kTableKinds, t.kind))}, {"radius", t.radius},
                        {"height", t.height}});
    }
    doc["tables"] = tables;
    json objects = json::array();
    for (const Object& o : s.objects) {
      json rgba = json::array();
      for (float c : o.rgba) rgba.push_back(static_cast<double>(c));
      objects.push_back({{"name", o.name}, {"shape", std::string(Label(kShapes, o.shape))},
                         {"size", Vec(o.size)}, {"rgba", rgba}, {"position", Vec(o.position)},
                         {"rpy", Vec(o.rpy)}, {"table", o.table}});
    }
    doc["objects"] = objects;
    doc["robot_start"] = {{"x", s.robot_start.x()}, {"y", s.robot_start.y()}, {"yaw", s.robot_start.z()}};
    doc["localization"] = std::string(Label(kModes, s.localization));
    doc["noise"] = {{"lidar_range_stddev", s.noise.lidar_range_stddev},
                    {"wheel_slip", s.noise.wheel_slip},
                    {"depth_stddev", s.noise.depth_stddev},
                    {"seed", s.noise.seed}};
    return doc.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
  } catch (...) {
    return "{}";
  }
}

}  // namespace youbot::sim

namespace youbot::sim {

std::string ScenariosDir() {
  if (const char* dir = std::getenv("YOUBOT_SIM_DIR"); dir && *dir) return std::string(dir) + "/scenarios";
#ifdef YOUBOT_SIM_SCENARIOS_DIR
  return YOUBOT_SIM_SCENARIOS_DIR;
#else
  return "sim/scenarios";
#endif
}

std::string DefaultScenarioPath() { return ScenariosDir() + "/default_house.json"; }

}  // namespace youbot::sim
