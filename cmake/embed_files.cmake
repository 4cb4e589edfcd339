# cmake -DOUT=file.cpp -DNAMESPACE=ns -DENTRIES="kName=path;kOther=path" -P embed_files.cmake
# Writes a C++ file defining `extern const char* const kName` in NAMESPACE for each entry,
# holding the file's text, so binaries carry their defaults and run from any folder.
set(body "// Generated at build time by cmake/embed_files.cmake. Do not edit.\nnamespace ${NAMESPACE} {\n")
foreach(entry IN LISTS ENTRIES)
  string(REPLACE "=" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 path)
  file(READ ${path} text)
  string(APPEND body "extern const char* const ${name};\nconst char* const ${name} = R\"coopnav_embed(${text})coopnav_embed\";\n")
endforeach()
string(APPEND body "}  // namespace ${NAMESPACE}\n")
file(WRITE ${OUT}.tmp "${body}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
