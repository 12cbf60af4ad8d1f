#include "server/net/static_files.h"

#include <algorithm>
#include <array>
#include <utility>

namespace rollout::server::net {
namespace fs = std::filesystem;

namespace {

bool IsPlainName(const std::string& segment) {
  if (segment.empty() || segment.front() == '.') return false;  // ".", "..", dotfiles
  return std::none_of(segment.begin(), segment.end(), [](char c) {
    return c == '/' || c == '\\' || c == '\0' || c == '%' || c == ':';
  });
}

// True if `path` is `root` or below it, comparing whole components (so "/web-evil" is not
// inside "/web").
bool IsInside(const fs::path& root, const fs::path& path) {
  auto r = root.begin();
  auto p = path.begin();
  for (; r != root.end(); ++r, ++p) {
    if (p == path.end() || *r != *p) return false;
  }
  return true;
}

Problem NotFound() { return MakeProblem(ProblemKind::kNotFound, "no such file"); }

}  // namespace

StaticFiles::StaticFiles(const fs::path& root) {
  std::error_code ec;
  fs::path canonical = fs::canonical(root, ec);
  if (!ec && fs::is_directory(canonical, ec)) root_ = std::move(canonical);
}

std::optional<std::string> StaticFiles::ContentTypeFor(const fs::path& path) {
  static const std::array<std::pair<const char*, const char*>, 11> kTypes = {{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".map", "application/json"},
      {".txt", "text/plain; charset=utf-8"},
      {".woff2", "font/woff2"},
  }};
  const std::string ext = path.extension().string();
  for (const auto& [e, type] : kTypes) {
    if (ext == e) return std::string(type);
  }
  return std::nullopt;
}

std::variant<ResolvedFile, Problem> StaticFiles::Resolve(
    const std::vector<std::string>& segments) const {
  if (root_.empty()) return NotFound();
  fs::path candidate = root_;
  for (size_t i = 0; i < segments.size(); ++i) {
    // Only the last segment may be empty (a trailing slash: the directory's index).
    if (segments[i].empty() && i + 1 == segments.size()) break;
    if (!IsPlainName(segments[i])) return NotFound();
    candidate /= segments[i];
  }
  std::error_code ec;
  if (fs::is_directory(candidate, ec)) candidate /= "index.html";
  // canonical() resolves every symlink: a link pointing outside the root fails the prefix check.
  const fs::path canonical = fs::canonical(candidate, ec);
  if (ec || !IsInside(root_, canonical)) return NotFound();
  if (!fs::is_regular_file(canonical, ec) || ec) return NotFound();
  auto type = ContentTypeFor(canonical);
  if (!type) return NotFound();
  return ResolvedFile{canonical, std::move(*type)};
}

http::message_generator FileResponse(const ResolvedFile& file, const Request& req) {
  http::file_body::value_type body;
  beast::error_code ec;
  body.open(file.path.c_str(), beast::file_mode::scan, ec);
  if (ec) return ProblemResponse(NotFound(), req.version(), req.keep_alive());
  const auto size = body.size();
  if (req.method() == http::verb::head) {
    http::response<http::empty_body> res{http::status::ok, req.version()};
    res.set(http::field::content_type, file.content_type);
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.content_length(size);
    res.keep_alive(req.keep_alive());
    return res;
  }
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, req.version())};
  res.set(http::field::content_type, file.content_type);
  res.set(http::field::cache_control, "no-cache");
  res.set("X-Content-Type-Options", "nosniff");
  res.content_length(size);
  res.keep_alive(req.keep_alive());
  return res;
}

}  // namespace rollout::server::net
