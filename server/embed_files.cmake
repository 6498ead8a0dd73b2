# cmake -DDIR=server/ui -DFILES="index.html;app.js;style.css" -DTABLE=kUiFiles -DOUT=ui_embed.cpp
#   -P embed_files.cmake
# Embeds files (the web viewer's, GET /ui; the API reference's, GET /docs) into the binary: one
# raw string literal per file, with a strong ETag taken from the file's SHA-256, in the table
# TABLE (with TABLE "Count" its size). Text files only (UTF-8); the content type follows from the
# extension in embedded_assets.cpp.
set(delimiter "graspd_ui")
set(body "")
set(table "")
set(index 0)
foreach(name IN LISTS FILES)
  if(NOT name MATCHES "^[A-Za-z0-9._-]+$")
    message(FATAL_ERROR "embed_files: ${name}: file names are [A-Za-z0-9._-]+ (no folders)")
  endif()
  file(READ "${DIR}/${name}" text)
  string(FIND "${text}" ")${delimiter}\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "embed_files: ${DIR}/${name} contains the raw-string delimiter )${delimiter}\"")
  endif()
  file(SHA256 "${DIR}/${name}" digest)
  string(SUBSTRING "${digest}" 0 32 tag)
  string(APPEND body "constexpr char kFile${index}[] = R\"${delimiter}(${text})${delimiter}\";\n")
  string(APPEND table "    {\"${name}\", {kFile${index}, sizeof kFile${index} - 1}, \"\\\"${tag}\\\"\"},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE "${OUT}.tmp"
  "// Generated from ${DIR} by server/embed_files.cmake: do not edit.\n"
  "#include \"embedded_assets.h\"\n"
  "namespace grasp::server::detail {\n"
  "namespace {\n"
  "${body}"
  "}  // namespace\n"
  "const EmbeddedFile ${TABLE}[] = {\n"
  "${table}"
  "};\n"
  "const std::size_t ${TABLE}Count = ${index};\n"
  "}  // namespace grasp::server::detail\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
