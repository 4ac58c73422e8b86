// NPY path file (path_files/path_N.npy), read by read_npy_int64 and read_npy_path. Input: the file.
// Accepted failure: WorldError. On success the array's size matches its shape and every path cell
// lies in the 30 x 30 grid.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "sim/world.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ddpnav;
  const auto file = fuzz::scratch_dir() / "path_0.npy";
  fuzz::write_file(file, std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::expect_only<WorldError>([&] {
    const NpyInt64Array a = read_npy_int64(file.string());
    std::size_t count = 1;
    for (const std::size_t d : a.shape) count *= d;
    fuzz::require(count == a.values.size(), "NPY values do not match the shape");
  });
  fuzz::expect_only<WorldError>([&] {
    for (const GridCell& c : read_npy_path(file.string()))
      fuzz::require(c.row >= 0 && c.row < 30 && c.col >= 0 && c.col < 30, "a path cell outside the grid was accepted");
  });
  return 0;
}
