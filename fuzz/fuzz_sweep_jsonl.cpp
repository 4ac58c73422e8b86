// Sweep JSON-lines file, read by read_sweep_file (the reader of report, merge and resume), then
// through make_report and merge_sweep_files as `ddpnav report` and `ddpnav merge` use it. Input:
// the file. Accepted failure: SweepFileError. On success the header has a text config_hash and
// every episode a text key.
#include <cstddef>
#include <cstdint>
#include <string>

#include "bench/report.hpp"
#include "bench/sweep_file.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ddpnav;
  const auto file = fuzz::scratch_dir() / "sweep.jsonl";
  const auto merged = fuzz::scratch_dir() / "merged.jsonl";
  fuzz::write_file(file, std::string_view(reinterpret_cast<const char*>(data), size));
  bool readable = false;
  fuzz::expect_only<SweepFileError>([&] {
    const SweepFile f = read_sweep_file(file.string());
    fuzz::require(f.header.is_object() && f.header["config_hash"].is_string(), "a header without a text config_hash");
    for (const auto& e : f.episodes) fuzz::require(e.is_object() && e["key"].is_string(), "an episode without a text key");
    readable = true;
  });
  if (!readable) return 0;
  fuzz::expect_only<SweepFileError>([&] { make_report({file.string()}); });
  fuzz::expect_only<SweepFileError>([&] { merge_sweep_files({file.string()}, merged.string()); });
  return 0;
}
