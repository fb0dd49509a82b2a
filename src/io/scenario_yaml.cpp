#include "armplan/io/scenario_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>

#include "util/files.hpp"
#include "util/numbers.hpp"
#include "armplan/suite/suite.hpp"

namespace armplan {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}

  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(where_ + ": field '" + field + "': " + what);
  }

  static std::string show(const YAML::Node& n) {
    if (n.IsScalar()) return quote_value(n.Scalar());
    if (n.IsSequence()) return "a list";
    if (n.IsMap()) return "a map";
    return "nothing";
  }

  // Fails on any key of `map` not in `allowed`, on a key given twice (YAML
  // parsers keep the first or the last: neither is what was meant) and on a
  // key that is not a plain string.
  void only(const YAML::Node& map, const std::string& field,
            std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(field.empty() ? "(top level)" : field, "expected a map, got " + show(map));
    std::set<std::string> ok(allowed.begin(), allowed.end()), seen;
    for (const auto& kv : map) {
      if (!kv.first.IsScalar())
        fail(field.empty() ? "(top level)" : field, "a key must be a string, got " + show(kv.first));
      const std::string key = kv.first.Scalar();
      if (!seen.insert(key).second) fail(join(field, key_text(key)), "given twice");
      if (!ok.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(join(field, key_text(key)), "unknown field (expected one of: " + list + ")");
      }
    }
  }

  // A key as a field name: itself when short and printable, else quoted.
  static std::string key_text(const std::string& key) {
    const std::string q = quote_value(key);
    return q == "'" + key + "'" ? key : q;
  }

  static std::string join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

  YAML::Node required(const YAML::Node& map, const std::string& field,
                      const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n) fail(join(field, key), "missing");
    return n;
  }

  double number(const YAML::Node& n, const std::string& field) const {
    if (!n.IsScalar()) fail(field, "expected a number, got " + show(n));
    const std::string s = n.Scalar();
    if (auto v = parse_number(s)) return *v;
    fail(field, "expected a finite number, got " + quote_value(s));
  }

  // A whole number in [lo, hi]: the range in the message, whatever the size.
  int integer(const YAML::Node& n, const std::string& field, int lo, int hi) const {
    const double v = number(n, field);
    if (v != std::floor(v)) fail(field, "expected a whole number, got " + quote_value(n.Scalar()));
    if (!(v >= lo && v <= hi))
      fail(field, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                      quote_value(n.Scalar()));
    return static_cast<int>(v);
  }

  std::string text(const YAML::Node& n, const std::string& field, bool multiline = false) const {
    if (!n.IsScalar()) fail(field, "expected a string, got " + show(n));
    if (!valid_utf8(n.Scalar())) fail(field, "not valid UTF-8: " + quote_value(n.Scalar()));
    if (n.Scalar().size() > 4096)
      fail(field, "at most 4096 bytes, got " + std::to_string(n.Scalar().size()));
    // Control bytes would reach terminals and file names raw; a line break
    // only where a text may have several lines.
    for (const char ch : n.Scalar()) {
      const unsigned char c = static_cast<unsigned char>(ch);
      if ((c < 0x20 || c == 0x7f) && !(multiline && (c == '\n' || c == '\t')))
        fail(field, "control characters are not allowed, got " + quote_value(n.Scalar()));
    }
    return n.Scalar();
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& field) const {
    if (!n.IsSequence()) fail(field, "expected a list of numbers, got " + show(n));
    std::vector<double> v;
    for (size_t i = 0; i < n.size(); ++i)
      v.push_back(number(n[i], field + "[" + std::to_string(i) + "]"));
    return v;
  }

  std::vector<double> fixed(const YAML::Node& n, const std::string& field, size_t count) const {
    auto v = numbers(n, field);
    if (v.size() != count)
      fail(field, "expected " + std::to_string(count) + " numbers, got " +
                      std::to_string(v.size()));
    return v;
  }

  Elbow elbow(const YAML::Node& n, const std::string& field) const {
    const std::string s = text(n, field);
    if (s == "positive") return Elbow::positive;
    if (s == "negative") return Elbow::negative;
    fail(field, "expected 'positive' or 'negative' (the sign of the elbow angle q2), got " +
                    quote_value(s));
  }

  Interval interval(const YAML::Node& n, const std::string& field) const {
    auto v = fixed(n, field, 2);
    return {v[0], v[1]};
  }

  // A decimal number (src/util/numbers.hpp), or a multiple of pi: "pi",
  // "-pi", "pi/4", "2*pi", "-3*pi/4", "0.5 * pi / 2". Not recursive: the
  // factor before "pi" and the divisor after it are plain numbers.
  static std::optional<double> parse_number(const std::string& text) {
    auto trim = [](std::string_view t) {
      const size_t a = t.find_first_not_of(" \t");
      if (a == std::string_view::npos) return std::string_view{};
      const size_t b = t.find_last_not_of(" \t");
      return t.substr(a, b - a + 1);
    };
    const std::string_view s = trim(text);
    if (s.empty()) return std::nullopt;
    const size_t pos = s.find("pi");
    if (pos == std::string_view::npos) return parse_real(s);
    std::string_view pre = trim(s.substr(0, pos)), post = trim(s.substr(pos + 2));
    double factor = 1.0;
    if (pre == "-") {
      factor = -1.0;
    } else if (pre == "+" || pre.empty()) {
    } else if (pre.back() == '*') {
      const auto f = parse_real(trim(pre.substr(0, pre.size() - 1)));
      if (!f) return std::nullopt;
      factor = *f;
    } else {
      return std::nullopt;
    }
    if (!post.empty()) {
      if (post[0] != '/') return std::nullopt;
      const auto dv = parse_real(trim(post.substr(1)));
      if (!dv || *dv == 0) return std::nullopt;
      factor /= *dv;
    }
    return factor * kPi;
  }

 private:
  std::string where_;
};

}  // namespace

Scenario parse_scenario_yaml(const std::string& text, const std::string& where) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + ": malformed YAML at line " + std::to_string(e.mark.line + 1) +
                     ", column " + std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  Reader rd(where);
  if (!root || root.IsNull()) throw InputError(where + ": the file is empty");
  rd.only(root, "", {"name", "description", "robot", "start", "goal", "via_points",
                     "obstacles", "weights", "bounds", "max_time", "samples_per_segment",
                     "verification", "smooth"});
  Scenario s = *builtin_scenario("paper-free");  // defaults of formulation.md
  s.description.clear();
  s.name = rd.text(rd.required(root, "", "name"), "name");
  if (root["description"]) s.description = rd.text(root["description"], "description", true);

  const YAML::Node robot = rd.required(root, "", "robot");
  rd.only(robot, "robot", {"lengths", "masses", "torque_limits", "gravity"});
  s.robot.lengths = rd.numbers(rd.required(robot, "robot", "lengths"), "robot.lengths");
  s.robot.masses = rd.numbers(rd.required(robot, "robot", "masses"), "robot.masses");
  s.robot.torque_limits =
      rd.numbers(rd.required(robot, "robot", "torque_limits"), "robot.torque_limits");
  if (robot["gravity"]) s.robot.gravity = rd.number(robot["gravity"], "robot.gravity");

  const YAML::Node start = rd.required(root, "", "start");
  rd.only(start, "start", {"position", "orientation_deg", "elbow", "joints_deg"});
  s.start = PoseSpec{};
  if (start["joints_deg"]) {
    if (start["position"] || start["orientation_deg"] || start["elbow"])
      rd.fail("start", "give either joints_deg or position/orientation_deg/elbow, not both");
    for (double v : rd.numbers(start["joints_deg"], "start.joints_deg"))
      s.start.joints.push_back(v * kDeg);
  } else {
    const auto p = rd.fixed(rd.required(start, "start", "position"), "start.position", 2);
    s.start.x = p[0];
    s.start.y = p[1];
    if (s.robot.lengths.size() >= 3)
      s.start.orientation =
          rd.number(rd.required(start, "start", "orientation_deg"), "start.orientation_deg") *
          kDeg;
    else if (start["orientation_deg"])
      rd.fail("start.orientation_deg", "a 2-link arm has no free orientation");
    s.start.elbow = rd.elbow(rd.required(start, "start", "elbow"), "start.elbow");
  }

  const YAML::Node goal = rd.required(root, "", "goal");
  rd.only(goal, "goal", {"position", "elbow"});
  const auto g = rd.fixed(rd.required(goal, "goal", "position"), "goal.position", 2);
  s.goal_x = g[0];
  s.goal_y = g[1];
  s.goal_elbow = rd.elbow(rd.required(goal, "goal", "elbow"), "goal.elbow");

  if (root["via_points"])
    s.via_points = rd.integer(root["via_points"], "via_points", 0, limits::kMaxViaPoints);
  s.obstacles.clear();
  if (const YAML::Node obs = root["obstacles"]) {
    if (!obs.IsSequence() && !obs.IsNull())
      rd.fail("obstacles", "expected a list of circles, got " + Reader::show(obs));
    if (obs.IsSequence() && obs.size() > static_cast<size_t>(limits::kMaxObstacles))
      rd.fail("obstacles", "at most " + std::to_string(limits::kMaxObstacles) + ", got " +
                               std::to_string(obs.size()));
    for (size_t i = 0; obs.IsSequence() && i < obs.size(); ++i) {
      const std::string f = "obstacles[" + std::to_string(i) + "]";
      rd.only(obs[i], f, {"center", "radius"});
      const auto c = rd.fixed(rd.required(obs[i], f, "center"), f + ".center", 2);
      s.obstacles.push_back({c[0], c[1], rd.number(rd.required(obs[i], f, "radius"),
                                                   f + ".radius")});
    }
  }
  if (root["weights"]) {
    const auto w = rd.fixed(root["weights"], "weights", 4);
    for (int i = 0; i < 4; ++i) s.weights[i] = w[i];
  }
  if (const YAML::Node b = root["bounds"]) {
    rd.only(b, "bounds", {"via_angle", "final_orientation", "via_velocity", "segment_time"});
    if (b["via_angle"]) s.via_angle = rd.interval(b["via_angle"], "bounds.via_angle");
    if (b["final_orientation"])
      s.redundancy = rd.interval(b["final_orientation"], "bounds.final_orientation");
    if (b["via_velocity"]) s.via_velocity = rd.interval(b["via_velocity"], "bounds.via_velocity");
    if (b["segment_time"]) s.segment_time = rd.interval(b["segment_time"], "bounds.segment_time");
  }
  if (root["max_time"]) s.max_time = rd.number(root["max_time"], "max_time");
  if (root["samples_per_segment"])
    s.samples_per_segment =
        rd.integer(root["samples_per_segment"], "samples_per_segment", 2, limits::kMaxSamples);
  if (const YAML::Node v = root["verification"]) {
    rd.only(v, "verification", {"samples_per_segment", "torque_tolerance", "clearance_tolerance"});
    if (v["samples_per_segment"])
      s.verify_samples_per_segment =
          rd.integer(v["samples_per_segment"], "verification.samples_per_segment", 2,
                     limits::kMaxVerifySamples);
    if (v["torque_tolerance"])
      s.torque_tolerance = rd.number(v["torque_tolerance"], "verification.torque_tolerance");
    if (v["clearance_tolerance"])
      s.clearance_tolerance =
          rd.number(v["clearance_tolerance"], "verification.clearance_tolerance");
  }
  if (const YAML::Node sm = root["smooth"]) {
    rd.only(sm, "smooth", {"clearance_margin", "torque_margin", "smoothing", "exchange_rounds"});
    if (sm["clearance_margin"])
      s.clearance_margin = rd.number(sm["clearance_margin"], "smooth.clearance_margin");
    if (sm["torque_margin"]) s.torque_margin = rd.number(sm["torque_margin"], "smooth.torque_margin");
    if (sm["smoothing"]) s.smoothing = rd.number(sm["smoothing"], "smooth.smoothing");
    if (sm["exchange_rounds"])
      s.exchange_rounds = rd.integer(sm["exchange_rounds"], "smooth.exchange_rounds", 0,
                                     limits::kMaxExchangeRounds);
  }
  validate(s, where);
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  return parse_scenario_yaml(read_input_file(path, "scenario file", limits::kMaxFileBytes), path);
}

std::string suite_instance_yaml(const std::string& id) {
  return scenario_to_yaml(suite_instance(id));
}

std::string suite_file_yaml(const std::string& suite) {
  std::ostringstream os;
  os << "# The instances of problem suite " << suite
     << " (armplan suite list --yaml). fingerprint: FNV-1a of the\n"
        "# instance's scenario YAML (armplan suite show ID); a generator that changes an\n"
        "# instance changes its fingerprint, and the test suite says so.\n"
     << "suite: " << suite << "\ninstances:\n";
  for (const SuiteEntry& e : suite_entries(suite)) {
    const std::string yaml = suite_instance_yaml(e.id);
    os << "  - {id: " << e.id << ", dimension: "
       << layout_of(parse_scenario_yaml(yaml, e.id)).dimension() << ", fingerprint: \""
       << fingerprint(yaml) << "\"}\n";
  }
  return os.str();
}

Scenario resolve_scenario(const std::string& name_or_path) {
  if (auto s = builtin_scenario(name_or_path)) return *s;
  std::error_code ec;
  if (std::filesystem::exists(name_or_path, ec)) return load_scenario_file(name_or_path);
  // A path the system cannot look up (a folder without search permission,
  // a symbolic link loop, a name too long) says why, not "no such file".
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    throw InputError("scenario file " + quote_value(name_or_path) + " cannot be looked up (" +
                     ec.message() + ")");
  // A suite instance is what its YAML says (suite show prints the same text),
  // so the two routes give the same scenario to the last bit.
  if (is_suite_instance(name_or_path))
    return parse_scenario_yaml(suite_instance_yaml(name_or_path), name_or_path);
  std::string names;
  for (const auto& n : builtin_scenarios()) names += (names.empty() ? "" : ", ") + n;
  throw InputError("scenario '" + name_or_path + "' is neither a built-in scenario (" + names +
                   "), a suite instance (armplan suite list) nor an existing file");
}

namespace {

// Each line of a block-style YAML text by its key path ("robot.lengths",
// "obstacles.1.radius"): the keys of the lines above it at smaller
// indentation, list items numbered from 1.
std::vector<std::pair<std::string, std::string>> yaml_fields(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::vector<std::pair<size_t, std::string>> parents;  // (indentation, key)
  std::map<std::string, int> items;                     // list items so far, by parent path
  std::istringstream in(text);
  auto path_of = [&] {
    std::string p;
    for (const auto& [indent, key] : parents) p += (p.empty() ? "" : ".") + key;
    return p;
  };
  for (std::string line; std::getline(in, line);) {
    size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos) continue;
    std::string rest = line.substr(indent);
    while (!parents.empty() && parents.back().first >= indent) parents.pop_back();
    if (rest.rfind("- ", 0) == 0) {  // a list item: numbered, its first key on the same line
      const std::string number = std::to_string(++items[path_of()]);
      parents.emplace_back(indent, number);
      indent += 2;
      rest = rest.substr(2);
    }
    const size_t colon = rest.find(':');
    const std::string key = colon == std::string::npos ? rest : rest.substr(0, colon);
    std::string value = colon == std::string::npos ? "" : rest.substr(colon + 1);
    value.erase(0, value.find_first_not_of(' '));
    const std::string path = path_of();
    if (value.empty()) {
      parents.emplace_back(indent, key);  // a block below
      continue;
    }
    out.emplace_back((path.empty() ? "" : path + ".") + key, value);
  }
  return out;
}

}  // namespace

std::vector<std::string> definition_changes(const std::string& before, const std::string& after) {
  const auto a = yaml_fields(before), b = yaml_fields(after);
  std::map<std::string, std::string> in_b(b.begin(), b.end()), in_a(a.begin(), a.end());
  std::vector<std::string> out;
  for (const auto& [k, v] : a) {
    const auto it = in_b.find(k);
    if (it == in_b.end())
      out.push_back(k + ": " + v + " -> (none)");
    else if (it->second != v)
      out.push_back(k + ": " + v + " -> " + it->second);
  }
  for (const auto& [k, v] : b)
    if (!in_a.count(k)) out.push_back(k + ": (none) -> " + v);
  return out;
}

std::string scenario_to_yaml(const Scenario& s) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  auto seq = [&](const std::vector<double>& v) {
    out << YAML::Flow << YAML::BeginSeq;
    for (double x : v) out << x;
    out << YAML::EndSeq;
  };
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  if (!s.description.empty()) out << YAML::Key << "description" << YAML::Value << s.description;
  out << YAML::Key << "robot" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "lengths" << YAML::Value;
  seq(s.robot.lengths);
  out << YAML::Key << "masses" << YAML::Value;
  seq(s.robot.masses);
  out << YAML::Key << "torque_limits" << YAML::Value;
  seq(s.robot.torque_limits);
  out << YAML::Key << "gravity" << YAML::Value << s.robot.gravity << YAML::EndMap;
  out << YAML::Key << "start" << YAML::Value << YAML::BeginMap;
  if (!s.start.joints.empty()) {
    std::vector<double> deg;
    for (double q : s.start.joints) deg.push_back(q / kDeg);
    out << YAML::Key << "joints_deg" << YAML::Value;
    seq(deg);
  } else {
    out << YAML::Key << "position" << YAML::Value;
    seq({s.start.x, s.start.y});
    if (s.robot.dof() >= 3)
      out << YAML::Key << "orientation_deg" << YAML::Value << s.start.orientation / kDeg;
    out << YAML::Key << "elbow" << YAML::Value << to_string(s.start.elbow);
  }
  out << YAML::EndMap;
  out << YAML::Key << "goal" << YAML::Value << YAML::BeginMap << YAML::Key << "position"
      << YAML::Value;
  seq({s.goal_x, s.goal_y});
  out << YAML::Key << "elbow" << YAML::Value << to_string(s.goal_elbow) << YAML::EndMap;
  out << YAML::Key << "via_points" << YAML::Value << s.via_points;
  out << YAML::Key << "obstacles" << YAML::Value << YAML::BeginSeq;
  for (const Circle& c : s.obstacles) {
    out << YAML::BeginMap << YAML::Key << "center" << YAML::Value;
    seq({c.x, c.y});
    out << YAML::Key << "radius" << YAML::Value << c.radius << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "weights" << YAML::Value;
  seq({s.weights[0], s.weights[1], s.weights[2], s.weights[3]});
  out << YAML::Key << "bounds" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "via_angle" << YAML::Value;
  seq({s.via_angle.lower, s.via_angle.upper});
  out << YAML::Key << "final_orientation" << YAML::Value;
  seq({s.redundancy.lower, s.redundancy.upper});
  out << YAML::Key << "via_velocity" << YAML::Value;
  seq({s.via_velocity.lower, s.via_velocity.upper});
  out << YAML::Key << "segment_time" << YAML::Value;
  seq({s.segment_time.lower, s.segment_time.upper});
  out << YAML::EndMap;
  if (std::isfinite(s.max_time)) out << YAML::Key << "max_time" << YAML::Value << s.max_time;
  out << YAML::Key << "samples_per_segment" << YAML::Value << s.samples_per_segment;
  out << YAML::Key << "verification" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "samples_per_segment" << YAML::Value << s.verify_samples_per_segment;
  out << YAML::Key << "torque_tolerance" << YAML::Value << s.torque_tolerance;
  out << YAML::Key << "clearance_tolerance" << YAML::Value << s.clearance_tolerance;
  out << YAML::EndMap;
  out << YAML::Key << "smooth" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "clearance_margin" << YAML::Value << s.clearance_margin;
  out << YAML::Key << "torque_margin" << YAML::Value << s.torque_margin;
  out << YAML::Key << "smoothing" << YAML::Value << s.smoothing;
  out << YAML::Key << "exchange_rounds" << YAML::Value << s.exchange_rounds;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace armplan
