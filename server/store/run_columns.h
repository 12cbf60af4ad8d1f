#pragma once
// A run record's document columns, as every store writes and reads them at its SQL edge:
// params, layout, summary, error and end_status hold JSON text made by the API codec
// (api/codec.h, read back with api/stored_json.h), so people reading the database, and the
// database's own JSON functions (the run_summaries view, the summary filter of List), see the
// documents the API shows; events' values are [[name, value], ...]. Text that is not the
// expected document reads as the field's default (a stored NULL as "unset"). The JSON stays in
// run_columns.cc: this header names only the domain's types and strings.
#include <optional>
#include <string>

#include "rollout/core/channels.h"
#include "server/store/run_record.h"

namespace rollout::server {

struct RunDocuments {
  std::string params;
  std::string layout;
  std::optional<std::string> summary;  // SQL NULL while unset
  std::optional<std::string> error;
  std::optional<std::string> end;
};

RunDocuments DocumentsOf(const RunRecord& run);
// Only the columns an update writes (summary, error, end; params and layout left empty): a
// run's params and layout never change after its insert.
RunDocuments FinalDocumentsOf(const RunRecord& run);
// Sets run.params, layout, summary, error and end from the columns' text (nullopt: NULL).
void ReadDocuments(RunRecord& run, const std::optional<std::string>& params,
                   const std::optional<std::string>& layout,
                   const std::optional<std::string>& summary,
                   const std::optional<std::string>& error, const std::optional<std::string>& end);

// The summary column alone (a study's member table reads only it); nullopt for NULL or text that
// is not a summary object.
std::optional<core::Summary> ReadSummaryDocument(const std::optional<std::string>& summary);

// The error column of a run found `running` at start-up.
std::string InterruptedErrorDocument();

std::string EventValuesDocument(const core::Event& event);
// Appends the [[name, value], ...] pairs of `document` to event.values (others are skipped).
void ReadEventValues(core::Event& event, const std::optional<std::string>& document);

}  // namespace rollout::server
