#include "server/jobs/live_command_text.h"

#include <charconv>

namespace rollout::server {
namespace {

std::string Number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::optional<double> ReadNumber(std::string_view s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

std::string FormatLiveCommand(const LiveCommand& command) {
  if (const auto* pace = std::get_if<PaceCommand>(&command)) return "pace " + Number(pace->speed);
  if (const auto* pause = std::get_if<PauseCommand>(&command)) {
    return pause->paused ? "pause" : "resume";
  }
  if (const auto* disturb = std::get_if<DisturbCommand>(&command)) {
    std::string out = "disturb";
    for (const auto& [name, value] : disturb->set) out += " " + name + "=" + Number(value);
    return out;
  }
  return "cancel";
}

std::optional<LiveCommand> ParseLiveCommandText(std::string_view text) {
  if (text == "pause") return LiveCommand(PauseCommand{true});
  if (text == "resume") return LiveCommand(PauseCommand{false});
  if (text == "cancel") return LiveCommand(CancelCommand{});
  if (text.substr(0, 5) == "pace ") {
    auto speed = ReadNumber(text.substr(5));
    if (!speed) return std::nullopt;
    return LiveCommand(PaceCommand{*speed});
  }
  if (text.substr(0, 7) != "disturb") return std::nullopt;
  DisturbCommand d;
  std::string_view rest = text.substr(7);
  while (!rest.empty()) {
    if (rest.front() != ' ') return std::nullopt;
    rest.remove_prefix(1);
    const std::size_t end = rest.find(' ');
    const std::string_view item = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end);
    const std::size_t eq = item.rfind('=');
    if (eq == std::string_view::npos || eq == 0) return std::nullopt;
    auto value = ReadNumber(item.substr(eq + 1));
    if (!value) return std::nullopt;
    d.set[std::string(item.substr(0, eq))] = *value;
  }
  return LiveCommand(std::move(d));
}

}  // namespace rollout::server
