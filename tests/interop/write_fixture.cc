// rollout_interop_fixture DIR: writes a small table of awkward doubles with the MCAP and Arrow
// encoders, for the node tests that read them back with the ecosystem's own readers
// (@mcap/core, apache-arrow). Files written:
//   fixture.f64     the rows, row-major, as raw little-endian doubles (the truth)
//   fixture.json    {"channels":[{name,unit,description}...],"rows":N,"metadata":{...},
//                    "mcap_chunk_bytes":..,"arrow_batch_rows":..}
//   fixture.mcap    McapWriter, fed in uneven batches
//   fixture.arrows  ArrowStreamWriter, fed in uneven batches
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include "rollout/api/arrow_stream_writer.h"
#include "rollout/api/codec.h"
#include "rollout/api/mcap_writer.h"

namespace {

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) {
    std::cerr << "cannot write " << path << "\n";
    std::exit(1);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: rollout_interop_fixture DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::vector<rollout::core::ChannelInfo> channels = {
      {"t", "s", "time"},
      {"x", "m", "a smooth signal"},
      {"odd", "1", "values that test bit-exactness: signed zero, NaN payloads, extremes"},
      {"w\u00e4rme \"q\"", "J", "a channel name that needs JSON escaping"}};
  const double specials[] = {
      -0.0,
      0.0,
      std::bit_cast<double>(std::uint64_t{0x7ff8000000000123}),  // quiet NaN, payload 0x123
      std::bit_cast<double>(std::uint64_t{0xfff800000000beef}),  // negative quiet NaN
      std::numeric_limits<double>::infinity(),
      -std::numeric_limits<double>::infinity(),
      std::numeric_limits<double>::denorm_min(),
      -std::numeric_limits<double>::max(),
      0.1,
      1.0 / 3.0,
      5e-324 * 3,
      123456789.123456789};
  const std::size_t rows = 3000, w = channels.size();
  std::vector<double> values(rows * w);
  for (std::size_t r = 0; r < rows; ++r) {
    values[r * w + 0] = static_cast<double>(r) * 1e-3;  // t = 0, 1 ms, ...
    values[r * w + 1] = std::sin(static_cast<double>(r) * 0.01);
    values[r * w + 2] = specials[r % std::size(specials)];
    values[r * w + 3] = -static_cast<double>(r) / 7.0;
  }
  const std::vector<std::pair<std::string, std::string>> metadata = {
      {"run", "r_fixture"}, {"scenario", "fixture.awkward"}, {"params", R"({"k":1.5})"}};
  const std::size_t chunk_bytes = 16 * 1024, batch_rows = 1000;

  rollout::api::McapOptions mcap_options;
  mcap_options.topic = "/rollout/r_fixture/fixture.awkward";
  mcap_options.metadata = metadata;
  mcap_options.chunk_bytes = chunk_bytes;
  rollout::api::McapWriter mcap(channels, mcap_options);
  rollout::api::ArrowStreamWriter arrow(channels, {metadata, batch_rows});
  std::string mcap_bytes, arrow_bytes;
  mcap.Begin(mcap_bytes);
  arrow.Begin(arrow_bytes);
  // Uneven batches (1, 2, 3, ... rows) so batching inside the writers is exercised.
  for (std::size_t r = 0, n = 1; r < rows; r += n, ++n) {
    const std::size_t take = std::min(n, rows - r);
    mcap.AddRows(values.data() + r * w, take, mcap_bytes);
    arrow.AddRows(values.data() + r * w, take, arrow_bytes);
  }
  mcap.Finish(mcap_bytes);
  arrow.Finish(arrow_bytes);

  WriteFile(dir + "/fixture.mcap", mcap_bytes);
  WriteFile(dir + "/fixture.arrows", arrow_bytes);
  WriteFile(dir + "/fixture.f64",
            std::string(reinterpret_cast<const char*>(values.data()), values.size() * 8));
  rollout::api::Json info = {{"rows", rows},
                             {"mcap_chunk_bytes", chunk_bytes},
                             {"arrow_batch_rows", batch_rows},
                             {"topic", mcap_options.topic}};
  for (const auto& c : channels) info["channels"].push_back(rollout::api::ToJson(c));
  for (const auto& [k, v] : metadata) info["metadata"][k] = v;
  WriteFile(dir + "/fixture.json", info.dump(2));
  return 0;
}
