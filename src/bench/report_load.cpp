// Reading sweep files for the report: each episode line's fields, each file's timing, and the
// grouping by configuration (shards of one sweep are united by key; other configurations become
// Table V's row groups, labelled by the values that differ).
#include <algorithm>

#include "bench/config_hash.hpp"
#include "bench/report_model.hpp"
#include "bench/sweep_file.hpp"
#include "config/config.hpp"

namespace ddpnav::report_detail {
namespace {

const nlohmann::json& field(const nlohmann::json& e, const char* name, const std::string& where) {
  if (!e.contains(name)) throw SweepFileError(where + ": episode line without \"" + name + "\"");
  return e[name];
}

Episode parse_episode(const nlohmann::json& e, const std::string& where) {
  Episode ep;
  ep.key = e["key"].get<std::string>();
  const std::string at = where + " (" + ep.key + ")";
  const auto& planner = field(e, "planner", at);
  const auto& speed = field(e, "max_speed", at);
  const auto& status = field(e, "status", at);
  if (!planner.is_string() || !speed.is_number() || !status.is_string())
    throw SweepFileError(at + ": planner must be text, max_speed a number, status text");
  ep.planner = planner.get<std::string>();
  ep.speed = speed.get<double>();
  // Files come from other machines: a speed beyond any robot's would overflow the cm/s key.
  if (!(ep.speed > 0.0 && ep.speed <= kMaxReportSpeed))
    throw SweepFileError(at + ": max_speed " + one_line(speed.dump(), 40) + " outside (0, 1000] m/s");
  ep.speed_key = speed_key(ep.speed);
  ep.status = status.get<std::string>();
  ep.world = e.contains("world") && e["world"].is_string() ? e["world"].get<std::string>() : "?";
  if (e.contains("time") && e["time"].is_number()) ep.time = e["time"].get<double>();
  if (e.contains("score") && e["score"].is_number()) ep.score = e["score"].get<double>();
  if (e.contains("timing") && e["timing"].is_object() && e["timing"].contains("wall_s") && e["timing"]["wall_s"].is_number())
    ep.wall_s = e["timing"]["wall_s"].get<double>();
  if (e.contains("cycles") && e["cycles"].is_number()) ep.cycles = e["cycles"].get<double>();
  if (e.contains("plan_ms_median") && e["plan_ms_median"].is_number()) ep.plan_ms_median = e["plan_ms_median"].get<double>();
  if (e.contains("plan_cpu_ms_median") && e["plan_cpu_ms_median"].is_number())
    ep.plan_cpu_ms_median = e["plan_cpu_ms_median"].get<double>();
  if (e.contains("timing") && e["timing"].is_object() && e["timing"].contains("cpu_s") && e["timing"]["cpu_s"].is_number())
    ep.cpu_s = e["timing"]["cpu_s"].get<double>();
  return ep;
}

FileInfo file_info(const SweepFile& f) {
  FileInfo info;
  info.path = f.path;
  info.hash = f.header["config_hash"].get<std::string>();
  const auto& sweep = f.header.contains("sweep") ? f.header["sweep"] : nlohmann::json::object();
  info.shard = sweep.contains("shard") && sweep["shard"].is_string() ? sweep["shard"].get<std::string>() : "?";
  if (sweep.contains("missing_worlds") && sweep["missing_worlds"].is_array()) info.missing_worlds = sweep["missing_worlds"].size();
  info.episodes = f.episodes.size();
  info.partial = f.trailing_partial_line;
  std::map<double, double> session_end;
  double compute = 0.0;
  bool timed = false;
  for (const auto& e : f.episodes) {
    if (!e.contains("timing") || !e["timing"].is_object()) continue;
    const auto& t = e["timing"];
    if (t.contains("wall_s") && t["wall_s"].is_number()) {
      compute += t["wall_s"].get<double>();
      timed = true;
    }
    if (t.contains("cpu_s") && t["cpu_s"].is_number()) {
      info.cpu_s = info.cpu_s.value_or(0.0) + t["cpu_s"].get<double>();
      ++info.cpu_episodes;
    }
    if (t.contains("session") && t["session"].is_number() && t.contains("finished_unix") && t["finished_unix"].is_number()) {
      const double s = t["session"].get<double>(), end = t["finished_unix"].get<double>();
      auto [it, inserted] = session_end.emplace(s, end);
      if (!inserted) it->second = std::max(it->second, end);
    }
  }
  if (timed) info.compute_s = compute;
  if (!session_end.empty()) {
    double wall = 0.0;
    for (const auto& [start, end] : session_end) wall += std::max(0.0, end - start);
    info.wall_s = wall;
    info.sessions = session_end.size();
    info.first_start = session_end.begin()->first;
    double last = 0.0;
    for (const auto& [start, end] : session_end) last = std::max(last, end);
    info.last_end = last;
  }
  return info;
}

}  // namespace

ReportInputs load_report_inputs(const std::vector<std::string>& paths) {
  ReportInputs in;
  std::vector<Group>& groups = in.groups;
  std::vector<FileInfo>& infos = in.infos;
  for (const auto& path : paths) {
    const SweepFile f = read_sweep_file(path);
    infos.push_back(file_info(f));
    const std::string hash = f.header["config_hash"].get<std::string>();
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) { return g.hash == hash; });
    if (it == groups.end()) {
      Group g;
      g.hash = hash;
      g.version = f.header.contains("version") && f.header["version"].is_string() ? f.header["version"].get<std::string>() : "?";
      g.config = f.header.contains("config") ? f.header["config"] : nlohmann::json::object();
      groups.push_back(std::move(g));
      it = groups.end() - 1;
    }
    it->files.push_back(path);
    it->headers.push_back(f.header);
    std::size_t index = 0;
    for (const auto& e : f.episodes) {
      ++index;
      Episode ep = parse_episode(e, path + ": episode " + std::to_string(index));
      if (!it->keys.insert(ep.key).second) {
        ++it->duplicates;  // the same episode from an overlapping shard or a merged copy
        continue;
      }
      it->episodes.push_back(std::move(ep));
    }
  }
  return in;
}

// The swept parameter of Table V: the configuration leaves that differ between groups.
std::vector<std::string> find_swept_keys(std::vector<Group>& groups) {
  std::map<std::string, std::vector<nlohmann::json>> values;
  for (std::size_t i = 0; i < groups.size(); ++i) {
    for (auto& [k, v] : flatten_json(groups[i].config)) {
      auto& slot = values[k];
      slot.resize(groups.size(), nlohmann::json("(absent)"));
      slot[i] = v;
    }
  }
  std::vector<std::string> swept;
  for (auto& [k, vs] : values) {
    vs.resize(groups.size(), nlohmann::json("(absent)"));
    if (vs.empty()) continue;
    const nlohmann::json& first = vs.front();  // clang 14 cannot capture a structured binding
    if (std::any_of(vs.begin(), vs.end(), [&](const nlohmann::json& v) { return v != first; })) {
      swept.push_back(k);
      for (std::size_t i = 0; i < groups.size(); ++i) groups[i].swept[k] = vs[i];
    }
  }
  const bool versions_differ =
      std::any_of(groups.begin(), groups.end(), [&](const Group& g) { return g.version != groups.front().version; });
  if (versions_differ) {
    swept.push_back("version");
    for (auto& g : groups) g.swept["version"] = g.version;
  }
  for (auto& g : groups) {
    std::string label;
    for (const auto& k : swept) label += (label.empty() ? "" : ", ") + k + " = " + json_value_text(g.swept[k]);
    g.label = label.empty() ? "configuration " + g.hash : label;
  }
  return swept;
}

}  // namespace ddpnav::report_detail
