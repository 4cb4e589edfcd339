// coopnav-config: prints the effective configuration, validates a file, or renders
// docs/CONFIG.md from the schema.
#include <CLI/CLI.hpp>

#include <iostream>
#include <nlohmann/json.hpp>

#include "coopnav/config/config.hpp"

int main(int argc, char** argv)
{
  CLI::App app{"coopnav-config: validate configuration and print the effective values or the key reference"};
  std::vector<std::string> files;
  std::vector<std::string> sets;
  bool markdown = false;
  bool json = false;
  app.add_option("--config", files, "YAML file(s) applied over the defaults, in order");
  app.add_option("--set", sets, "key=value override (repeatable)");
  app.add_flag("--markdown", markdown, "print docs/CONFIG.md (the key reference) instead");
  app.add_flag("--json", json, "print the effective configuration as one flat JSON object (for scripts)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "coopnav-config: " << e.what() << " (see --help)\n";
    return 2;
  }
  try {
    if (markdown) {
      std::cout << coopnav::config::Config::markdown();
    } else if (json) {
      const auto cfg = coopnav::config::Config::load(files, sets);
      nlohmann::json j;
      for (const auto& k : coopnav::config::Config::schema()) {
        if (k.type == "int") {
          j[k.key] = cfg.get_int(k.key);
        } else if (k.type == "double") {
          j[k.key] = cfg.get_double(k.key);
        } else if (k.type == "bool") {
          j[k.key] = cfg.get_bool(k.key);
        } else if (k.type == "doubles") {
          j[k.key] = cfg.get_doubles(k.key);
        } else if (k.type == "strings") {
          j[k.key] = cfg.get_strings(k.key);
        } else {
          j[k.key] = cfg.get_string(k.key);
        }
      }
      std::cout << j.dump(2) << "\n";
    } else {
      std::cout << coopnav::config::Config::load(files, sets).to_yaml();
    }
  } catch (const coopnav::config::ConfigError& e) {
    std::cerr << "coopnav-config: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
