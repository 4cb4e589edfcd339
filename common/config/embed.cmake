# Writes OUT: a C++ file holding deploy/config/default.yaml and schema.yaml as strings, so
# every executable carries its defaults and schema (runs from any folder, no lookup).
file(READ ${DEFAULTS} defaults)
file(READ ${SCHEMA} schema)
file(WRITE ${OUT}.tmp "// Generated from deploy/config at build time. Do not edit.\n"
  "namespace coopnav::config {\n"
  "extern const char* const kEmbeddedDefaults;\nextern const char* const kEmbeddedSchema;\n"
  "const char* const kEmbeddedDefaults = R\"coopnav_yaml(${defaults})coopnav_yaml\";\n"
  "const char* const kEmbeddedSchema = R\"coopnav_yaml(${schema})coopnav_yaml\";\n}\n")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
