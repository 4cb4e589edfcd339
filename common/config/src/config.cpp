#include "coopnav/config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace coopnav::config
{

// Generated at build time from deploy/config/{default,schema}.yaml (embedded_config.cpp).
extern const char* const kEmbeddedDefaults;
extern const char* const kEmbeddedSchema;

namespace
{

std::string emit(const YAML::Node& node)
{
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  return out.c_str();
}

std::string describe(const YAML::Node& node)
{
  std::string s = emit(node);
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

/// Flattens nested maps into dotted keys; sequences and scalars are leaves.
void flatten(const YAML::Node& node, const std::string& prefix, std::vector<std::pair<std::string, YAML::Node>>& out)
{
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else if (!prefix.empty()) {
    out.emplace_back(prefix, node);
  }
}

void insert_nested(YAML::Node node, const std::vector<std::string>& parts, std::size_t i, const YAML::Node& value)
{
  if (i + 1 == parts.size()) {
    node[parts[i]] = value;
    return;
  }
  if (!node[parts[i]]) {
    node[parts[i]] = YAML::Node(YAML::NodeType::Map);
  }
  insert_nested(node[parts[i]], parts, i + 1, value);
}

std::vector<KeySpec> parse_schema()
{
  std::vector<KeySpec> specs;
  const YAML::Node root = YAML::Load(kEmbeddedSchema);
  for (const auto& kv : root) {
    KeySpec s;
    s.key = kv.first.as<std::string>();
    const YAML::Node& n = kv.second;
    s.type = n["type"].as<std::string>();
    if (n["values"]) {
      s.values = n["values"].as<std::vector<std::string>>();
    }
    if (n["min"]) {
      s.has_min = true;
      s.min = n["min"].as<double>();
    }
    if (n["max"]) {
      s.has_max = true;
      s.max = n["max"].as<double>();
    }
    if (n["length"]) {
      s.length = n["length"].as<int>();
    }
    if (n["unit"]) {
      s.unit = n["unit"].as<std::string>();
    }
    s.description = n["description"].as<std::string>("");
    specs.push_back(std::move(s));
  }
  return specs;
}

const KeySpec* find_spec(const std::string& key)
{
  for (const auto& s : Config::schema()) {
    if (s.key == key) {
      return &s;
    }
  }
  return nullptr;
}

std::string join(const std::vector<std::string>& v)
{
  std::string out;
  for (const auto& s : v) {
    out += (out.empty() ? "" : ", ") + s;
  }
  return out;
}

std::string fmt_number(double v)
{
  std::ostringstream os;
  os << v;
  return os.str();
}

void check_range(const KeySpec& s, double v, const std::string& where)
{
  if (!std::isfinite(v)) {
    throw ConfigError(where + s.key + ": value must be finite");
  }
  if ((s.has_min && v < s.min) || (s.has_max && v > s.max)) {
    throw ConfigError(where + s.key + ": " + fmt_number(v) + " is out of range [" +
                      (s.has_min ? fmt_number(s.min) : "-inf") + ", " +
                      (s.has_max ? fmt_number(s.max) : "inf") + "]");
  }
}

bool is_integer_text(const std::string& t)
{
  if (t.empty()) {
    return false;
  }
  std::size_t i = (t[0] == '-' || t[0] == '+') ? 1 : 0;
  return i < t.size() && std::all_of(t.begin() + static_cast<long>(i), t.end(), [](char c) { return c >= '0' && c <= '9'; });
}

/// Checks `node` against `s`; returns the canonical text to store.
std::string validate(const KeySpec& s, const YAML::Node& node, const std::string& where)
{
  const std::string got = "got '" + describe(node) + "'";
  auto scalar = [&](const std::string& what) -> std::string {
    if (!node.IsScalar()) {
      throw ConfigError(where + s.key + ": expected " + what + ", " + got);
    }
    return node.Scalar();
  };
  if (s.type == "int") {
    const std::string t = scalar("an integer");
    if (!is_integer_text(t)) {
      throw ConfigError(where + s.key + ": expected an integer, " + got);
    }
    check_range(s, std::stod(t), where);
  } else if (s.type == "double") {
    scalar("a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(where + s.key + ": expected a number, " + got);
    }
    check_range(s, v, where);
  } else if (s.type == "bool") {
    scalar("true or false");
    try {
      node.as<bool>();
    } catch (const YAML::Exception&) {
      throw ConfigError(where + s.key + ": expected true or false, " + got);
    }
  } else if (s.type == "string") {
    scalar("a string");
  } else if (s.type == "enum") {
    const std::string t = scalar("one of " + join(s.values));
    if (std::find(s.values.begin(), s.values.end(), t) == s.values.end()) {
      throw ConfigError(where + s.key + ": '" + t + "' is not one of " + join(s.values));
    }
  } else if (s.type == "doubles") {
    if (!node.IsSequence()) {
      throw ConfigError(where + s.key + ": expected a list of numbers, " + got);
    }
    if (s.length >= 0 && static_cast<int>(node.size()) != s.length) {
      throw ConfigError(where + s.key + ": expected " + std::to_string(s.length) + " numbers, " + got);
    }
    std::vector<double> v;
    for (const auto& e : node) {
      try {
        v.push_back(e.as<double>());
      } catch (const YAML::Exception&) {
        throw ConfigError(where + s.key + ": expected a list of numbers, " + got);
      }
      check_range(s, v.back(), where);
    }
    if (s.length == 2 && v[0] > v[1]) {
      throw ConfigError(where + s.key + ": [min, max] has min > max, " + got);
    }
  } else if (s.type == "strings") {
    if (!node.IsSequence()) {
      throw ConfigError(where + s.key + ": expected a list of strings, " + got);
    }
    for (const auto& e : node) {
      if (!e.IsScalar()) {
        throw ConfigError(where + s.key + ": expected a list of strings, " + got);
      }
      if (!s.values.empty() && std::find(s.values.begin(), s.values.end(), e.Scalar()) == s.values.end()) {
        throw ConfigError(where + s.key + ": '" + e.Scalar() + "' is not one of " + join(s.values));
      }
    }
  }
  return emit(node);
}

}  // namespace

const std::vector<KeySpec>& Config::schema()
{
  static const std::vector<KeySpec> specs = parse_schema();
  return specs;
}

Config Config::load(const std::vector<std::string>& files, const std::vector<std::string>& overrides)
{
  Config c;
  c.apply_yaml_text(kEmbeddedDefaults, "defaults");
  for (const auto& s : schema()) {
    if (c.values_.count(s.key) == 0U) {
      throw ConfigError("defaults: key " + s.key + " has no default (deploy/config/default.yaml)");
    }
  }
  for (const auto& f : files) {
    std::ifstream in(f);
    if (!in) {
      throw ConfigError("config file '" + f + "': cannot be read (missing or no permission)");
    }
    std::stringstream ss;
    ss << in.rdbuf();
    c.apply_yaml_text(ss.str(), f);
  }
  for (const auto& o : overrides) {
    c.set(o);
  }
  return c;
}

void Config::apply_yaml_text(const std::string& text, const std::string& origin)
{
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError("config file '" + origin + "': invalid YAML at line " + std::to_string(e.mark.line + 1) +
                      ": " + e.msg);
  }
  if (root.IsNull()) {
    return;  // an empty file changes nothing
  }
  if (!root.IsMap()) {
    throw ConfigError("config file '" + origin + "': top level must be a mapping of keys");
  }
  std::vector<std::pair<std::string, YAML::Node>> leaves;
  flatten(root, "", leaves);
  for (const auto& [key, node] : leaves) {
    const KeySpec* s = find_spec(key);
    if (s == nullptr) {
      throw ConfigError("config file '" + origin + "': unknown key " + key);
    }
    values_[key] = validate(*s, node, "config file '" + origin + "': ");
  }
}

void Config::set(const std::string& assignment)
{
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ConfigError("--set '" + assignment + "': expected key=value");
  }
  assign(assignment.substr(0, eq), assignment.substr(eq + 1), "--set");
}

void Config::assign(const std::string& key, const std::string& yaml_value, const std::string& origin)
{
  const KeySpec* s = find_spec(key);
  if (s == nullptr) {
    throw ConfigError(origin + ": unknown key " + key);
  }
  YAML::Node node;
  try {
    node = YAML::Load(yaml_value);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": " + key + ": cannot read value '" + yaml_value + "': " + e.msg);
  }
  if (node.IsNull()) {
    node = YAML::Node(std::string());  // "key=" sets an empty string
  }
  // A string key takes the text as given, even if it looks like a number.
  if (s->type == "string") {
    node = YAML::Node(yaml_value);
  }
  values_[key] = validate(*s, node, origin + ": ");
}

const std::string& Config::raw(const std::string& key, const char* wanted) const
{
  const KeySpec* s = find_spec(key);
  if (s == nullptr) {
    throw ConfigError("config: no such key " + key + " (not in deploy/config/schema.yaml)");
  }
  if (s->type != wanted && !(std::string(wanted) == "string" && s->type == "enum")) {
    throw ConfigError("config: key " + key + " is of type " + s->type + ", read as " + wanted);
  }
  return values_.at(key);
}

std::int64_t Config::get_int(const std::string& key) const { return YAML::Load(raw(key, "int")).as<std::int64_t>(); }
double Config::get_double(const std::string& key) const { return YAML::Load(raw(key, "double")).as<double>(); }
bool Config::get_bool(const std::string& key) const { return YAML::Load(raw(key, "bool")).as<bool>(); }
std::string Config::get_string(const std::string& key) const
{
  const YAML::Node n = YAML::Load(raw(key, "string"));
  return n.IsNull() ? std::string() : n.as<std::string>();
}
std::vector<double> Config::get_doubles(const std::string& key) const
{
  return YAML::Load(raw(key, "doubles")).as<std::vector<double>>();
}
std::vector<std::string> Config::get_strings(const std::string& key) const
{
  return YAML::Load(raw(key, "strings")).as<std::vector<std::string>>();
}

std::string Config::to_yaml() const
{
  YAML::Node root(YAML::NodeType::Map);
  for (const auto& [key, text] : values_) {
    std::vector<std::string> parts;
    std::stringstream ss(key);
    for (std::string p; std::getline(ss, p, '.');) {
      parts.push_back(p);
    }
    insert_nested(root, parts, 0, YAML::Load(text));
  }
  YAML::Emitter out;
  out << root;
  return std::string(out.c_str()) + "\n";
}

std::string Config::markdown()
{
  const Config defaults = load();
  std::ostringstream md;
  md << "# Configuration\n\n"
     << "<!-- Generated by `coopnav-config --markdown` from deploy/config/schema.yaml and\n"
     << "     deploy/config/default.yaml; tests/unit/config checks it is current. Do not edit. -->\n\n"
     << "Every executable reads the built-in defaults (`deploy/config/default.yaml`), then each\n"
     << "`--config FILE` in order, then each `--set key=value` (the value is YAML: `0.3`, `[0, 300]`).\n"
     << "An unknown key, a value of the wrong type or out of range, or an unreadable file stops the\n"
     << "process with a one-line error naming the key or file, exit code 2. The environment variable\n"
     << "`COOPNAV_DDS_VENDOR` overrides `dds.vendor`.\n\n"
     << "| key | type | default | range / values | unit | meaning |\n|---|---|---|---|---|---|\n";
  for (const auto& s : schema()) {
    std::string range;
    if (!s.values.empty()) {
      range = join(s.values);
    } else if (s.has_min || s.has_max) {
      range = "[" + (s.has_min ? fmt_number(s.min) : std::string("-inf")) + ", " +
              (s.has_max ? fmt_number(s.max) : std::string("inf")) + "]";
    }
    std::string type = s.type;
    if (s.type == "doubles" && s.length >= 0) {
      type += " (" + std::to_string(s.length) + ")";
    }
    std::string desc = s.description;
    std::replace(desc.begin(), desc.end(), '|', '/');
    md << "| `" << s.key << "` | " << type << " | `" << defaults.values_.at(s.key) << "` | " << range << " | "
       << s.unit << " | " << desc << " |\n";
  }
  return md.str();
}

}  // namespace coopnav::config
