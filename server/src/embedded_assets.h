#pragma once
// Files compiled into graspd by server/embed_files.cmake: the web viewer (server/ui/, served at
// GET /ui and GET /ui/<file>) and the API reference (Redoc's rendering of openapi.json, served at
// GET /docs and GET /docs/<file>).

#include <cstddef>
#include <optional>
#include <string_view>

namespace grasp::server::detail {

/// One embedded file, as server/embed_files.cmake writes it.
struct EmbeddedFile {
  std::string_view name;  ///< file name, e.g. "app.js"
  std::string_view body;  ///< the file's bytes
  std::string_view etag;  ///< strong entity tag: "\"<32 hex of the file's SHA-256>\""
};

extern const EmbeddedFile kUiFiles[];
extern const std::size_t kUiFilesCount;
extern const EmbeddedFile kDocsFiles[];
extern const std::size_t kDocsFilesCount;

/// An embedded file ready to serve.
struct Asset {
  std::string_view body;
  std::string_view content_type;  ///< from the extension, e.g. "text/javascript; charset=utf-8"
  std::string_view etag;
};

/// The viewer's file a request path names: "/ui", "/ui/" and "/ui/index.html" are the page,
/// "/ui/<file>" another embedded file; nullopt for any other path (404).
std::optional<Asset> ui_asset(std::string_view path);
/// The same for the API reference under "/docs".
std::optional<Asset> docs_asset(std::string_view path);

/// The content type served for a file name, by its extension ("application/octet-stream" when
/// unknown).
std::string_view ui_content_type(std::string_view name);

}  // namespace grasp::server::detail
