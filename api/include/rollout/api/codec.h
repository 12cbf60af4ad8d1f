#pragma once
// JSON codec between the core's values and the wire (API.md). Errors carry a JSON pointer to the
// offending field (RFC 6901), e.g. "/params/rho_n".
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rollout/core/channels.h"
#include "rollout/core/scenario.h"
#include "rollout/core/simulate.h"
#include "rollout/core/sink.h"

namespace rollout::api {

using Json = nlohmann::json;

struct FieldError {
  std::string pointer;  // JSON pointer into the request document
  std::string message;
};

// Escapes one JSON-pointer reference token ("~" -> "~0", "/" -> "~1").
std::string PointerToken(const std::string& token);
// "/params/<field>" for a core Status field ("q0/2" -> "/params/q0/2").
std::string ParamPointer(const std::string& field);

Json ToJson(const core::ParamValue& value);
Json ToJson(const core::ParamSpec& spec);
Json ToJson(const core::ScenarioInfo& info);
Json ToJson(const core::ParamSet& params);
Json ToJson(const core::Summary& summary);  // object; non-finite values become null
Json ToJson(const core::Event& event);
Json ToJson(const core::SimStatus& status);
Json ToJson(const core::ChannelInfo& channel);
Json ToJson(const core::RunLayout& layout);

// Reads the `params` object of a run request against a scenario's schema: JSON types are checked
// here (numbers, integers, strings, arrays of numbers); ranges by core::ResolveParams. On error,
// `errors` gets one entry per offending field and the result is empty.
std::map<std::string, core::ParamValue> ParamsFromJson(const Json& params,
                                                       const core::ScenarioInfo& info,
                                                       std::vector<FieldError>& errors);

// Parses a command-line value ("0.05", "exact", "1,2,3" or "[1,2,3]") for a parameter.
core::Result<core::ParamValue> ParamFromText(const core::ParamSpec& spec, const std::string& text);

// CSV: a header row of channel names (first column t), then one row per sample, numbers in
// shortest round-trip form, so a CSV re-read gives the same doubles.
void WriteCsvHeader(std::ostream& out, const std::vector<core::ChannelInfo>& channels);
void WriteCsvRow(std::ostream& out, const double* row, size_t n);
std::string FormatDouble(double v);  // shortest round-trip text; "nan"/"inf" never expected
// Appends v as a JSON number (FormatDouble), or null when it is not finite (JSON has no NaN).
void AppendJsonNumber(std::string& out, double v);

}  // namespace rollout::api
