#ifndef COOPNAV__CONFIG__CONFIG_HPP_
#define COOPNAV__CONFIG__CONFIG_HPP_

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace coopnav::config
{

/// Bad configuration: the message is one line naming the key or file and the cause.
struct ConfigError : std::runtime_error
{
  using std::runtime_error::runtime_error;
};

/// One key of the schema (deploy/config/schema.yaml).
struct KeySpec
{
  std::string key;          ///< dotted, e.g. "fleet.vehicles"
  std::string type;         ///< int | double | bool | string | enum | doubles | strings
  std::vector<std::string> values;  ///< enum / strings: the allowed values
  bool has_min{false}, has_max{false};
  double min{0.0}, max{0.0};
  int length{-1};           ///< doubles: required length, -1 = any
  std::string unit;
  std::string description;
};

/// Validated configuration: the shipped defaults, then each file, then each --set, in order.
///
/// Every key must be in the schema, every value must have the key's type and range; the
/// first violation throws ConfigError. Defaults and schema are embedded in the binary at
/// build time, so executables run from any folder.
class Config
{
public:
  /// \param files YAML files (any subset of the default.yaml shape), applied in order.
  /// \param overrides "key=value" strings; the value is read as YAML ("0.3", "[0, 300]").
  static Config load(const std::vector<std::string>& files = {},
                     const std::vector<std::string>& overrides = {});

  std::int64_t get_int(const std::string& key) const;
  double get_double(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  std::string get_string(const std::string& key) const;  ///< string and enum keys
  std::vector<double> get_doubles(const std::string& key) const;
  std::vector<std::string> get_strings(const std::string& key) const;

  /// Applies one more "key=value" (same rules as load).
  void set(const std::string& assignment);

  /// The effective configuration as YAML (nested, like default.yaml).
  std::string to_yaml() const;

  static const std::vector<KeySpec>& schema();
  /// docs/CONFIG.md: every key with type, range, default, unit and meaning.
  static std::string markdown();

private:
  void apply_yaml_text(const std::string& text, const std::string& origin);
  void assign(const std::string& key, const std::string& yaml_value, const std::string& origin);
  const std::string& raw(const std::string& key, const char* wanted) const;

  std::map<std::string, std::string> values_;  // key -> value as canonical YAML (flow style)
};

}  // namespace coopnav::config

#endif  // COOPNAV__CONFIG__CONFIG_HPP_
