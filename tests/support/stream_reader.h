#pragma once
// Reads a run's WebSocket stream to its end and checks the protocol on the way: meta first,
// frames contiguous by first_index, then end, then a normal close.
#include <charconv>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "http_client.h"

namespace rollout::testing {

struct StreamLog {
  nlohmann::json meta;
  std::vector<std::vector<double>> rows;
  std::vector<nlohmann::json> events;
  std::vector<nlohmann::json> statuses;
  nlohmann::json end;
  bool dropped = false;
  bool contiguous = true;  // every frames message continued exactly where the last one ended
  unsigned close_code = 0;
};

inline std::vector<double> RowOf(const nlohmann::json& row) {
  std::vector<double> out;
  for (const auto& v : row) out.push_back(v.get<double>());
  return out;
}

// Consumes messages until the socket closes (or `limit` messages).
inline StreamLog ReadStream(WsClient& ws, std::chrono::milliseconds timeout = std::chrono::seconds(60)) {
  StreamLog log;
  bool first = true;
  while (auto msg = ws.ReadJson(timeout)) {
    const std::string type = msg->at("type");
    if (first) {
      CHECK(type == "meta");
      first = false;
    }
    if (type == "meta") {
      log.meta = *msg;
    } else if (type == "frames") {
      if (msg->at("first_index").get<size_t>() != log.rows.size()) log.contiguous = false;
      for (const auto& row : msg->at("rows")) log.rows.push_back(RowOf(row));
    } else if (type == "event") {
      log.events.push_back(*msg);
    } else if (type == "status") {
      log.statuses.push_back(*msg);
    } else if (type == "end") {
      log.end = *msg;
    } else if (type == "dropped") {
      log.dropped = true;
    }
  }
  log.close_code = ws.raw_close_code();
  return log;
}

// Rows of a samples CSV: lines starting with '#' are metadata, then a header row (first column
// t), then numbers. Returns the header in `header`.
inline std::vector<std::vector<double>> ParseCsv(const std::string& text,
                                                 std::vector<std::string>& header,
                                                 std::vector<std::string>* metadata = nullptr) {
  std::vector<std::vector<double>> rows;
  std::istringstream in(text);
  std::string line;
  bool have_header = false;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (metadata) metadata->push_back(line);
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!have_header) {
      header = cells;
      have_header = true;
      continue;
    }
    std::vector<double> row;
    for (const auto& c : cells) {
      double v = 0;
      const auto r = std::from_chars(c.data(), c.data() + c.size(), v);
      CHECK(r.ec == std::errc());
      row.push_back(v);
    }
    rows.push_back(row);
  }
  return rows;
}

inline std::vector<std::vector<double>> RowsOf(const nlohmann::json& samples) {
  std::vector<std::vector<double>> rows;
  for (const auto& row : samples.at("rows")) rows.push_back(RowOf(row));
  return rows;
}

// Polls GET /api/runs/{id} until the run has finished; returns the run.
inline nlohmann::json WaitFinished(HttpClient& client, const std::string& id,
                                   std::chrono::milliseconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    auto run = client.Get("/api/runs/" + id).json();
    const std::string status = run.at("status");
    if (status != "queued" && status != "running") return run;
    if (std::chrono::steady_clock::now() > deadline) return run;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace rollout::testing
