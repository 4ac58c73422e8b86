// Gazebo SDF world (world_N.world, tinyxml2), read by load_gazebo_world with a valid path file of
// our own beside it. Input: the .world text. Accepted failure: WorldError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "npy_support.hpp"
#include "world_contract.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ddpnav;
  const auto& dir = fuzz::scratch_dir();
  static const bool path_written = [&] {
    fuzz::write_file(dir / "path_files" / "path_0.npy", fuzz::straight_npy_path());
    return true;
  }();
  (void)path_written;
  fuzz::write_file(dir / "world_0.world", std::string_view(reinterpret_cast<const char*>(data), size));
  fuzz::expect_only<WorldError>([&] { fuzz::check_world_contract(load_gazebo_world((dir / "world_0.world").string())); });
  return 0;
}
