#pragma once
// The static viewer under a web root (STYLE.md 12). A request path is served only if:
//   every decoded segment is a plain name (not empty, not "." or "..", no leading '.', no '/',
//   '\\', NUL or '%' -- so %2e%2e, %2f, %5c, %00 and double encoding are refused);
//   the file's canonical path (symlinks resolved) lies inside the canonical root;
//   it is a regular file whose extension is on the allow-list (html js mjs css json svg png ico
//   map txt woff2).
// A directory (or "/") serves its index.html.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "server/net/problem.h"

namespace rollout::server::net {

struct ResolvedFile {
  std::filesystem::path path;  // canonical, inside the root
  std::string content_type;
};

class StaticFiles {
 public:
  // `root` need not exist (then every request is 404).
  explicit StaticFiles(const std::filesystem::path& root);

  // The file for decoded path segments, or the problem (404 for anything refused: a client
  // learns nothing about what lies outside the root).
  std::variant<ResolvedFile, Problem> Resolve(const std::vector<std::string>& segments) const;

  // Content type for an allow-listed extension (".js" -> "text/javascript"), else nullopt.
  static std::optional<std::string> ContentTypeFor(const std::filesystem::path& path);

  const std::filesystem::path& root() const { return root_; }

 private:
  std::filesystem::path root_;  // canonical; empty if it did not exist
};

// GET (or HEAD) response for a resolved file: file_body, Content-Type, Cache-Control no-cache,
// X-Content-Type-Options nosniff. A file that vanished meanwhile is a 404 problem.
http::message_generator FileResponse(const ResolvedFile& file, const Request& req);

}  // namespace rollout::server::net
