#include "server/handlers/samples_format.h"

#include <cmath>
#include <sstream>

#include "rollout/api/codec.h"

namespace rollout::server::handlers {

using api::Json;

std::string SamplesToJson(const SampleTable& table, std::int64_t every) {
  Json channels = Json::array();
  for (const auto& c : table.channels) channels.push_back(api::ToJson(c));
  std::string out;
  const SampleRows& rows = table.rows;
  out.reserve(static_cast<size_t>(256 + rows.values.size() * 20 + rows.indices.size() * 8));
  out += R"({"run":)";
  out += Json(table.run.id).dump();
  out += R"(,"channels":)";
  out += channels.dump(-1, ' ', false, Json::error_handler_t::replace);
  out += R"(,"first_index":)";
  out += rows.indices.empty() ? "null" : std::to_string(rows.indices.front());
  out += R"(,"every":)";
  out += std::to_string(every);
  out += R"(,"indices":[)";
  for (size_t i = 0; i < rows.indices.size(); ++i) {
    if (i) out += ',';
    out += std::to_string(rows.indices[i]);
  }
  out += R"(],"rows":[)";
  const auto w = static_cast<size_t>(rows.width);
  for (size_t r = 0; r < rows.indices.size(); ++r) {
    out += r ? ",[" : "[";
    for (size_t c = 0; c < w; ++c) {
      if (c) out += ',';
      const double v = rows.values[r * w + c];
      out += std::isfinite(v) ? api::FormatDouble(v) : "null";
    }
    out += ']';
  }
  out += "]}";
  return out;
}

std::string SamplesToCsv(const SampleTable& table) {
  std::ostringstream out;
  const RunRecord& run = table.run;
  out << "# rollout " << ROLLOUT_VERSION << "\n";
  out << "# run: " << run.id << "\n";
  out << "# scenario: " << run.scenario << "\n";
  out << "# status: " << ToString(run.status) << "\n";
  out << "# seed: " << run.seed << "\n";
  out << "# params: " << api::ToJson(run.params).dump(-1, ' ', false, Json::error_handler_t::replace)
      << "\n";
  out << "# units: ";
  for (size_t i = 0; i < table.channels.size(); ++i) {
    out << (i ? "," : "") << table.channels[i].name << "=" << table.channels[i].unit;
  }
  out << "\n";
  api::WriteCsvHeader(out, table.channels);
  const SampleRows& rows = table.rows;
  const auto w = static_cast<size_t>(rows.width);
  for (size_t r = 0; r < rows.indices.size(); ++r) {
    api::WriteCsvRow(out, rows.values.data() + r * w, w);
  }
  return out.str();
}

}  // namespace rollout::server::handlers
