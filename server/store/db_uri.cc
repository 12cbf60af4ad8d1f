#include "server/store/db_uri.h"

#include <libpq-fe.h>

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace rollout::server {
namespace {

// The scheme of "scheme://..." (RFC 3986 section 3.1), or empty if `text` does not start so.
std::string_view SchemeOf(std::string_view text) {
  const auto sep = text.find("://");
  if (sep == std::string_view::npos || sep == 0) return {};
  if (std::isalpha(static_cast<unsigned char>(text[0])) == 0) return {};
  for (std::size_t i = 1; i < sep; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (std::isalnum(c) == 0 && c != '+' && c != '-' && c != '.') return {};
  }
  return text.substr(0, sep);
}

std::string PercentDecoded(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out += static_cast<char>(std::stoi(std::string(s.substr(i + 1, 2)), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

struct Span {
  std::size_t at = std::string::npos;
  std::size_t size = 0;
};

// Where the password is written in a libpq URI: after the user in the authority
// ("postgresql://user:PASSWORD@host"), or the query parameter "password=PASSWORD".
std::vector<Span> PasswordSpans(std::string_view uri, std::size_t authority_begin) {
  std::vector<Span> spans;
  const std::size_t authority_end = std::min(uri.find_first_of("/?#", authority_begin), uri.size());
  const std::string_view authority = uri.substr(authority_begin, authority_end - authority_begin);
  if (const auto at = authority.rfind('@'); at != std::string_view::npos) {
    if (const auto colon = authority.find(':'); colon < at) {
      spans.push_back({authority_begin + colon + 1, at - colon - 1});
    }
  }
  if (const auto q = uri.find('?'); q != std::string_view::npos) {
    std::size_t p = q + 1;
    while (p < uri.size()) {
      const std::size_t end = std::min(uri.find('&', p), uri.size());
      const std::string_view param = uri.substr(p, end - p);
      constexpr std::string_view kKey = "password=";
      if (param.substr(0, kKey.size()) == kKey) {
        spans.push_back({p + kKey.size(), param.size() - kKey.size()});
      }
      p = end + 1;
    }
  }
  return spans;
}

void ReplaceAll(std::string& text, const std::string& what, std::string_view with) {
  if (what.empty()) return;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + with.size())) {
    text.replace(at, what.size(), with);
  }
}

}  // namespace

std::string DbUri::Scrub(std::string message) const {
  if (password.empty()) return message;
  ReplaceAll(message, password, "***");
  ReplaceAll(message, PercentDecoded(password), "***");
  return message;
}

ServiceResult<DbUri> ParseDbUri(std::string_view text, std::string_view what) {
  DbUri uri;
  uri.target = std::string(text);
  const std::string_view scheme = SchemeOf(text);
  if (scheme.empty()) {
    uri.display = uri.target;
    return uri;
  }
  std::string lower;
  for (char c : scheme) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  uri.display = uri.target;
  const std::vector<Span> spans = PasswordSpans(text, scheme.size() + 3);
  // Back to front, so earlier offsets stay valid.
  for (auto it = spans.rbegin(); it != spans.rend(); ++it) {
    if (uri.password.empty()) uri.password = std::string(text.substr(it->at, it->size));
    uri.display.replace(it->at, it->size, "***");
  }
  if (lower != "postgresql" && lower != "postgres") {
    return ServiceError::Invalid(std::string(what) + ": unknown database URI scheme '" +
                                 std::string(scheme) +
                                 "://' (postgresql:// or postgres:// for PostgreSQL, a plain "
                                 "file path for SQLite)");
  }
  uri.kind = DbUri::Kind::kPostgres;
  // libpq recognises only the lower-case prefixes; schemes are case-insensitive (RFC 3986 3.1).
  uri.target.replace(0, scheme.size(), lower);
  char* error = nullptr;
  PQconninfoOption* options = PQconninfoParse(uri.target.c_str(), &error);
  if (options == nullptr) {
    std::string reason = error != nullptr ? error : "out of memory";
    PQfreemem(error);
    while (!reason.empty() && (reason.back() == '\n' || reason.back() == ' ')) reason.pop_back();
    return ServiceError::Invalid(uri.Scrub(std::string(what) + ": not a valid PostgreSQL URI (" +
                                           reason + "): " + uri.display));
  }
  PQconninfoFree(options);
  return uri;
}

}  // namespace rollout::server
