#include "bench/sweep_file.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

namespace ddpnav {

const std::vector<std::string>& volatile_episode_fields() {
  static const std::vector<std::string> fields = {"timing", "plan_ms_median", "plan_ms_max", "plan_cpu_ms_median"};
  return fields;
}

nlohmann::json reproducible_part(const nlohmann::json& episode) {
  nlohmann::json copy = episode;
  for (const auto& f : volatile_episode_fields()) copy.erase(f);
  return copy;
}

bool for_each_sweep_line(const std::string& content, const std::string& path, const std::string& not_json_note,
                         const std::function<void(SweepLine&)>& on_line) {
  std::size_t start = 0;
  int line_number = 0;
  while (start < content.size()) {
    const std::size_t nl = content.find('\n', start);
    if (nl == std::string::npos) return true;
    ++line_number;
    const std::string text = content.substr(start, nl - start);
    start = nl + 1;
    if (text.empty()) continue;
    SweepLine line;
    line.number = line_number;
    try {
      line.json = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
      throw SweepFileError(path + ":" + std::to_string(line_number) + ": not a JSON line" + not_json_note + " (" +
                           e.what() + ")");
    }
    const nlohmann::json& j = line.json;
    if (j.is_object() && j.contains("type") && j["type"].is_string()) line.type = j["type"].get<std::string>();
    on_line(line);
  }
  return false;
}

std::string episode_key(const SweepLine& line, const std::string& path) {
  const nlohmann::json& j = line.json;
  if (!j.contains("key") || !j["key"].is_string())
    throw SweepFileError(path + ":" + std::to_string(line.number) + ": episode line without a \"key\"");
  return j["key"].get<std::string>();
}

SweepFile read_sweep_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SweepFileError(path + ": cannot open the sweep file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string content = buffer.str();
  if (content.empty()) throw SweepFileError(path + ": the file is empty (not a ddpnav bench file)");

  SweepFile file;
  file.path = path;
  file.trailing_partial_line = for_each_sweep_line(content, path, "", [&](SweepLine& line) {
    const std::string where = path + ":" + std::to_string(line.number);
    if (file.header.is_null()) {
      if (line.type != "header")
        throw SweepFileError(where + ": the first line is not a ddpnav bench header (\"type\":\"header\")");
      if (!line.json.contains("config_hash") || !line.json["config_hash"].is_string())
        throw SweepFileError(where + ": the header has no config_hash");
      file.header = std::move(line.json);
      return;
    }
    if (line.type == "header") throw SweepFileError(where + ": a second header line (files concatenated? use merge)");
    if (line.type != "episode") return;  // other record types are for future use
    episode_key(line, path);
    file.episodes.push_back(std::move(line.json));
  });
  if (file.header.is_null()) throw SweepFileError(path + ": no complete header line (not a ddpnav bench file)");
  return file;
}

MergeSummary merge_sweep_files(const std::vector<std::string>& inputs, const std::string& output_path) {
  if (inputs.empty()) throw SweepFileError("merge: no input files");
  std::vector<SweepFile> files;
  files.reserve(inputs.size());
  for (const auto& p : inputs) files.push_back(read_sweep_file(p));
  const std::string hash = files.front().header["config_hash"].get<std::string>();
  for (const auto& f : files) {
    const std::string h = f.header["config_hash"].get<std::string>();
    if (h != hash)
      throw SweepFileError("merge: " + f.path + " has config_hash " + h + " but " + files.front().path + " has " + hash +
                           ": files of different configurations cannot be merged (report them side by side instead)");
  }

  MergeSummary summary;
  summary.files = files.size();
  std::map<std::string, const nlohmann::json*> by_key;
  std::map<std::string, std::string> origin;
  for (const auto& f : files) {
    for (const auto& e : f.episodes) {
      const std::string key = e["key"].get<std::string>();
      auto [it, inserted] = by_key.emplace(key, &e);
      if (inserted) {
        origin[key] = f.path;
        continue;
      }
      if (reproducible_part(*it->second) != reproducible_part(e))
        throw SweepFileError("merge: episode '" + key + "' differs between " + origin[key] + " and " + f.path +
                             " (same key and configuration must give the same result)");
      ++summary.duplicates;
    }
  }

  nlohmann::json header = files.front().header;
  if (header.contains("sweep") && header["sweep"].is_object()) header["sweep"]["shard"] = "1/1";
  header["merged_from"] = inputs;
  // The shards merged (a merged header's own shard is 1/1), so a report can name the ones missing.
  std::set<std::string> shards;
  for (const auto& f : files) {
    if (f.header.contains("merged_shards") && f.header["merged_shards"].is_array()) {
      for (const auto& s : f.header["merged_shards"])
        if (s.is_string()) shards.insert(s.get<std::string>());
    } else if (f.header.contains("sweep") && f.header["sweep"].is_object() && f.header["sweep"].contains("shard") &&
               f.header["sweep"]["shard"].is_string()) {
      shards.insert(f.header["sweep"]["shard"].get<std::string>());
    }
  }
  header["merged_shards"] = shards;

  const std::string tmp = output_path + ".merge-tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw SweepFileError(output_path + ": cannot write the merged file");
    out << header.dump() << '\n';
    for (const auto& [key, e] : by_key) out << e->dump() << '\n';
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw SweepFileError(output_path + ": write failed (disk full?)");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, output_path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    throw SweepFileError(output_path + ": cannot move the merged file into place: " + ec.message());
  }
  summary.episodes = by_key.size();
  return summary;
}

}  // namespace ddpnav
