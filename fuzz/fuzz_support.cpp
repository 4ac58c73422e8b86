#include "fuzz_support.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <system_error>

#include <unistd.h>

namespace ddpnav::fuzz {
namespace {
std::filesystem::path g_dir;
void remove_scratch() {
  std::error_code ec;
  if (!g_dir.empty()) std::filesystem::remove_all(g_dir, ec);
}
}  // namespace

const std::filesystem::path& scratch_dir() {
  if (g_dir.empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ddpnav-fuzz-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) contract_broken("cannot create a scratch directory (fuzz harness, not a finding)");
    g_dir = tmpl;
    std::atexit(remove_scratch);
  }
  return g_dir;
}

void write_file(const std::filesystem::path& path, std::string_view bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) contract_broken("cannot write a scratch file (fuzz harness, not a finding)");
}

void contract_broken(const std::string& what) {
  std::fprintf(stderr, "ddpnav fuzz: contract broken: %s\n", what.c_str());
  std::abort();
}

Parts split_parts(const std::uint8_t* data, std::size_t size) {
  const std::string_view all(reinterpret_cast<const char*>(data), size);
  const std::size_t at = all.find("%%\n");
  if (at == std::string_view::npos) return {all, {}, false};
  return {all.substr(0, at), all.substr(at + 3), true};
}

}  // namespace ddpnav::fuzz
