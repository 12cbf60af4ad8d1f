#include "server/net/target.h"

#include <boost/url/parse.hpp>
#include <boost/url/url_view.hpp>
// Boost.URL is used header-only: its sources are compiled in exactly this translation unit.
#include <boost/url/src.hpp>

namespace rollout::server::net {

std::optional<Target> ParseTarget(std::string_view target, std::string* error) {
  auto parsed = boost::urls::parse_origin_form(target);
  if (!parsed) {
    if (error) *error = "request target is not a valid origin-form URI (" +
                        parsed.error().message() + ")";
    return std::nullopt;
  }
  const boost::urls::url_view& url = *parsed;
  Target out;
  for (const auto& segment : url.segments()) out.segments.push_back(segment);
  out.has_query = url.has_query();
  boost::urls::encoding_opts opts;
  opts.space_as_plus = true;
  for (const auto& param : url.params(opts)) out.query[param.key] = param.value;
  return out;
}

}  // namespace rollout::server::net
