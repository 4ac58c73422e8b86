// Shared by the libFuzzer targets: a private scratch directory for the files the loaders read, and
// the contract every target asserts: a parse either succeeds with finite, in-range values or
// fails with the project's error type for that input; anything else (another exception, a
// sanitizer report, a hang) is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>

namespace ddpnav::fuzz {

/// A directory of this process's own, created on first use and removed at exit.
const std::filesystem::path& scratch_dir();

/// Writes `bytes` to `path` (creating its parent directories), replacing what was there.
void write_file(const std::filesystem::path& path, std::string_view bytes);

/// Prints the broken contract and aborts, which libFuzzer records as a crash with its input.
[[noreturn]] void contract_broken(const std::string& what);

inline void require(bool ok, const char* what) {
  if (!ok) contract_broken(what);
}

/// The input split at the first "%%\n": the part before and the part after (empty, with
/// `found` false, when the marker is absent).
struct Parts {
  std::string_view first, second;
  bool found = false;
};
Parts split_parts(const std::uint8_t* data, std::size_t size);

/// Runs `parse`; the project's `Error` is an accepted outcome, every other exception breaks the
/// contract.
template <class Error, class Parse>
void expect_only(Parse&& parse) {
  try {
    parse();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    contract_broken(std::string("an exception other than the parser's error type: ") + e.what());
  } catch (...) {
    contract_broken("a non-std exception");
  }
}

}  // namespace ddpnav::fuzz
