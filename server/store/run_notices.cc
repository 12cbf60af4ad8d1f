#include "server/store/run_notices.h"

#include <charconv>
#include <vector>

namespace rollout::server {
namespace {

constexpr const char* kKinds[] = {"stored", "batch", "changed", "deleted", "command", "resync"};

std::vector<std::string_view> SplitTabs(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t tab = text.find('\t', start);
    out.push_back(text.substr(start, tab == std::string_view::npos ? tab : tab - start));
    if (tab == std::string_view::npos) return out;
    start = tab + 1;
  }
}

std::optional<std::int64_t> Int(std::string_view s) {
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

RunNoticeAroundEvents FormatRunNoticeAroundEvents(const RunNotice& n) {
  RunNoticeAroundEvents out;
  out.head = kKinds[static_cast<int>(n.kind)];
  for (const std::string& f : {n.from, n.run_id, std::string(ToString(n.status)), n.study,
                               std::to_string(n.samples)}) {
    out.head += '\t';
    out.head += f;
  }
  out.head += '\t';
  out.tail = '\t';
  out.tail += n.to;
  out.tail += '\t';
  out.tail += n.command;  // last: the only field that may hold anything but a tab
  return out;
}

std::string FormatRunNotice(const RunNotice& n) {
  RunNoticeAroundEvents text = FormatRunNoticeAroundEvents(n);
  return text.head + std::to_string(n.events) + text.tail;
}

std::optional<RunNotice> ParseRunNotice(std::string_view text) {
  std::vector<std::string_view> f = SplitTabs(text);
  if (f.size() < 9) return std::nullopt;
  RunNotice n;
  bool known = false;
  for (int k = 0; k < 6; ++k) {
    if (f[0] == kKinds[k]) {
      n.kind = static_cast<RunNotice::Kind>(k);
      known = true;
    }
  }
  auto status = ParseRunStatus(f[3]);
  auto samples = Int(f[5]);
  auto events = Int(f[6]);
  if (!known || !status || !samples || !events) return std::nullopt;
  n.from = f[1];
  n.run_id = f[2];
  n.status = *status;
  n.study = f[4];
  n.samples = *samples;
  n.events = *events;
  n.to = f[7];
  // The command is the rest of the line, tabs and all.
  const std::size_t offset = static_cast<std::size_t>(f[8].data() - text.data());
  n.command = text.substr(offset);
  return n;
}

}  // namespace rollout::server
