// BARN text world (worlds/world_N.txt) and its path file (paths/path_N.txt), read by
// load_text_world. Input: the world text, optionally "%%\n" and the path text (a straight path of
// our own is used when there is none). Accepted failure: WorldError.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "fuzz_support.hpp"
#include "world_contract.hpp"

namespace {

std::string straight_path() {
  // Row 15 from column 0 to 29, in the path file's 'row col x_harness y_harness x_geom y_geom' form.
  std::string text;
  for (int col = 0; col < 30; ++col) {
    char line[96];
    std::snprintf(line, sizeof line, "15 %d %.3f %.3f 0 0\n", col, 0.15 * 15 - 4.575, 0.15 * col + 5.075);
    text += line;
  }
  return text;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ddpnav;
  static const std::string default_path = straight_path();
  const auto& dir = fuzz::scratch_dir();
  const fuzz::Parts parts = fuzz::split_parts(data, size);
  fuzz::write_file(dir / "worlds" / "world_0.txt", parts.first);
  fuzz::write_file(dir / "paths" / "path_0.txt", parts.found ? std::string(parts.second) : default_path);
  fuzz::expect_only<WorldError>([&] { fuzz::check_world_contract(load_text_world((dir / "worlds" / "world_0.txt").string())); });
  return 0;
}
