// coopnav-config: prints the effective configuration, validates a file, or renders
// docs/CONFIG.md from the schema.
#include <CLI/CLI.hpp>

#include <iostream>

#include "coopnav/config/config.hpp"

int main(int argc, char** argv)
{
  CLI::App app{"coopnav-config: validate configuration and print the effective values or the key reference"};
  std::vector<std::string> files;
  std::vector<std::string> sets;
  bool markdown = false;
  app.add_option("--config", files, "YAML file(s) applied over the defaults, in order")->check(CLI::ExistingFile);
  app.add_option("--set", sets, "key=value override (repeatable)");
  app.add_flag("--markdown", markdown, "print docs/CONFIG.md (the key reference) instead");
  CLI11_PARSE(app, argc, argv);
  try {
    if (markdown) {
      std::cout << coopnav::config::Config::markdown();
    } else {
      std::cout << coopnav::config::Config::load(files, sets).to_yaml();
    }
  } catch (const coopnav::config::ConfigError& e) {
    std::cerr << "coopnav-config: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
