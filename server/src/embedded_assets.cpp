// Lookup of the embedded files (the tables are generated: ui_embed.cpp, docs_embed.cpp).

#include "embedded_assets.h"

namespace grasp::server::detail {

std::string_view ui_content_type(std::string_view name) {
  struct Entry {
    std::string_view extension;
    std::string_view type;
  };
  static constexpr Entry kTypes[] = {
      {".html", "text/html; charset=utf-8"}, {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},   {".svg", "image/svg+xml"},
      {".json", "application/json"},         {".txt", "text/plain; charset=utf-8"},
  };
  for (const Entry& e : kTypes) {
    if (name.size() > e.extension.size() && name.ends_with(e.extension)) return e.type;
  }
  return "application/octet-stream";
}

namespace {

/// The file of files[0..count) that path names under root ("<root>", "<root>/": index.html).
std::optional<Asset> asset_under(std::string_view root, const EmbeddedFile* files,
                                 std::size_t count, std::string_view path) {
  if (!path.starts_with(root)) return std::nullopt;
  std::string_view name = path.substr(root.size());
  if (name.empty() || name == "/") {
    name = "index.html";
  } else if (name.front() == '/') {
    name.remove_prefix(1);
  } else {
    return std::nullopt;  // "/uix"
  }
  for (std::size_t i = 0; i < count; ++i) {
    const EmbeddedFile& f = files[i];
    if (f.name == name) return Asset{f.body, ui_content_type(f.name), f.etag};
  }
  return std::nullopt;
}

}  // namespace

std::optional<Asset> ui_asset(std::string_view path) {
  return asset_under("/ui", kUiFiles, kUiFilesCount, path);
}

std::optional<Asset> docs_asset(std::string_view path) {
  return asset_under("/docs", kDocsFiles, kDocsFilesCount, path);
}

}  // namespace grasp::server::detail
