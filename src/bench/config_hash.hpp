// The full configuration that produced a result, as JSON, and its stable hash: every sweep file
// records both, so a number can always be traced to its settings and files of different settings never mix.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "config/config.hpp"

namespace ddpnav {

/// FNV-1a 64's offset basis, the standard one (configuration hashes, shard assignment).
inline constexpr std::uint64_t kFnv1a64Basis = 14695981039346656037ull;
/// FNV-1a, 64 bit: stable across platforms and releases (std::hash is neither). The project's one
/// string hash; `basis` exists for episode_seed, which has always used another start value.
std::uint64_t fnv1a64(std::string_view text, std::uint64_t basis = kFnv1a64Basis);
/// 16 lower-case hex digits.
std::string hex64(std::uint64_t value);

/// A YAML node as JSON. Plain scalars become numbers, booleans or null where YAML 1.2 core reads
/// them so; quoted scalars stay strings. Numbers are canonical (1.40 and 1.4 give the same JSON).
nlohmann::json yaml_to_json(const YAML::Node& node);

/// {stem: content} for every *.yaml in the store's directory, overrides applied.
nlohmann::json configuration_json(const ConfigStore& store);

/// Hash of the configuration and the program version: FNV-1a 64 of the canonical (key-sorted)
/// JSON text of {"config": config, "version": version}, as 16 hex digits.
std::string configuration_hash(const nlohmann::json& config, const std::string& program_version);

/// "a.b.c" -> scalar JSON value, for every leaf of a nested object (arrays are leaves).
std::vector<std::pair<std::string, nlohmann::json>> flatten_json(const nlohmann::json& object);

/// Lines "key: A -> B" for the leaves that differ between two configurations (at most `limit`).
std::vector<std::string> configuration_differences(const nlohmann::json& a, const nlohmann::json& b,
                                                   std::size_t limit = 20);

}  // namespace ddpnav
