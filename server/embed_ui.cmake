# cmake -DDIR=server/ui -DFILES="index.html;app.js;style.css" -DOUT=ui_embed.cpp -P embed_ui.cmake
# Embeds the web viewer's files (GET /ui, GET /ui/<file>) into the binary: one raw string
# literal per file, with a strong ETag taken from the file's SHA-256. Text files only (UTF-8);
# the content type follows from the extension in ui_assets.cpp.
set(delimiter "graspd_ui")
set(body "")
set(table "")
set(index 0)
foreach(name IN LISTS FILES)
  if(NOT name MATCHES "^[A-Za-z0-9._-]+$")
    message(FATAL_ERROR "embed_ui: ${name}: file names are [A-Za-z0-9._-]+ (no folders)")
  endif()
  file(READ "${DIR}/${name}" text)
  string(FIND "${text}" ")${delimiter}\"" clash)
  if(NOT clash EQUAL -1)
    message(FATAL_ERROR "embed_ui: ${DIR}/${name} contains the raw-string delimiter )${delimiter}\"")
  endif()
  file(SHA256 "${DIR}/${name}" digest)
  string(SUBSTRING "${digest}" 0 32 tag)
  string(APPEND body "constexpr char kFile${index}[] = R\"${delimiter}(${text})${delimiter}\";\n")
  string(APPEND table "    {\"${name}\", {kFile${index}, sizeof kFile${index} - 1}, \"\\\"${tag}\\\"\"},\n")
  math(EXPR index "${index} + 1")
endforeach()
file(WRITE "${OUT}.tmp"
  "// Generated from server/ui/ by server/embed_ui.cmake: do not edit.\n"
  "#include \"ui_assets.h\"\n"
  "namespace grasp::server::detail {\n"
  "namespace {\n"
  "${body}"
  "}  // namespace\n"
  "const EmbeddedFile kUiFiles[] = {\n"
  "${table}"
  "};\n"
  "const std::size_t kUiFileCount = ${index};\n"
  "}  // namespace grasp::server::detail\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")
