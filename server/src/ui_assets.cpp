// Lookup of the web viewer's embedded files (the table is generated: ui_embed.cpp).

#include "ui_assets.h"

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

std::optional<Asset> ui_asset(std::string_view path) {
  constexpr std::string_view kRoot = "/ui";
  if (!path.starts_with(kRoot)) return std::nullopt;
  std::string_view name = path.substr(kRoot.size());
  if (name.empty() || name == "/") {
    name = "index.html";
  } else if (name.front() == '/') {
    name.remove_prefix(1);
  } else {
    return std::nullopt;  // "/uix"
  }
  for (std::size_t i = 0; i < kUiFileCount; ++i) {
    const EmbeddedFile& f = kUiFiles[i];
    if (f.name == name) return Asset{f.body, ui_content_type(f.name), f.etag};
  }
  return std::nullopt;
}

}  // namespace grasp::server::detail
