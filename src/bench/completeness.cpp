#include "bench/completeness.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>

#include "bench/config_hash.hpp"
#include "bench/sweep.hpp"

namespace ddpnav {
namespace {

using nlohmann::json;

std::vector<std::string> strings_of(const json& j, const char* name) {
  if (!j.contains(name) || !j[name].is_array()) throw std::invalid_argument(std::string("no \"") + name + "\" list");
  std::vector<std::string> out;
  for (const auto& v : j[name]) {
    if (!v.is_string()) throw std::invalid_argument(std::string("\"") + name + "\" holds a non-text value");
    out.push_back(v.get<std::string>());
  }
  return out;
}

/// The sweep options a header records, enough for plan_sweep. Throws std::invalid_argument naming
/// what the header lacks.
SweepOptions options_from_header(const json& header) {
  if (!header.contains("sweep") || !header["sweep"].is_object()) throw std::invalid_argument("no \"sweep\" object");
  const json& s = header["sweep"];
  SweepOptions o;
  o.worlds = strings_of(s, "worlds");
  o.planners = strings_of(s, "planners");
  if (!s.contains("speeds") || !s["speeds"].is_array()) throw std::invalid_argument("no \"speeds\" list");
  for (const auto& v : s["speeds"]) {
    if (!v.is_number()) throw std::invalid_argument("\"speeds\" holds a non-number");
    o.speeds.push_back(v.get<double>());
  }
  if (!s.contains("trials") || !s["trials"].is_number_integer()) throw std::invalid_argument("no integer \"trials\"");
  if (!s.contains("seed") || !s["seed"].is_number_unsigned()) throw std::invalid_argument("no unsigned \"seed\"");
  o.trials = s["trials"].get<int>();
  o.seed = s["seed"].get<std::uint64_t>();
  o.allowed_planners = {};  // the file's planners were accepted when it was written
  o.out_path = "-";
  // The BARN worlds the sweep left out are the only ones it did not plan; no BARN copy is needed here.
  std::set<std::string> missing;
  if (s.contains("missing_worlds") && s["missing_worlds"].is_array())
    for (const auto& m : s["missing_worlds"])
      if (m.is_string()) missing.insert(m.get<std::string>());
  o.skip_missing_worlds = true;
  o.barn_exists = [missing](int index) { return !missing.count("barn:" + std::to_string(index)); };
  return o;
}

/// The shards a header names: its own "sweep.shard", or a merged file's "merged_shards".
std::vector<Shard> shards_named(const json& header) {
  std::vector<Shard> out;
  auto add = [&](const json& text) {
    if (!text.is_string()) return;
    try {
      out.push_back(parse_shard(text.get<std::string>()));
    } catch (const std::invalid_argument&) {  // an unreadable shard only loses the per-shard detail
    }
  };
  if (header.contains("merged_shards") && header["merged_shards"].is_array()) {
    for (const auto& t : header["merged_shards"]) add(t);
  } else if (header.contains("sweep") && header["sweep"].is_object() && header["sweep"].contains("shard")) {
    add(header["sweep"]["shard"]);
  }
  return out;
}

std::vector<ShardGap> shard_gaps(const std::vector<EpisodeJob>& jobs, const std::set<std::string>& present,
                                 const std::vector<Shard>& named) {
  std::set<int> counts;
  std::set<std::pair<int, int>> seen;
  for (const auto& s : named) {
    if (s.count > 1) counts.insert(s.count);
    seen.insert({s.index, s.count});
  }
  std::vector<ShardGap> gaps;
  for (int n : counts) {
    std::vector<ShardGap> all(static_cast<std::size_t>(n));
    for (int k = 1; k <= n; ++k) all[static_cast<std::size_t>(k - 1)] = {k, n, 0, 0, seen.count({k, n}) > 0};
    for (const auto& job : jobs) {
      // The rule of in_shard (key hash mod N), computed once per job rather than once per shard.
      ShardGap& g = all[fnv1a64(job.key()) % static_cast<std::uint64_t>(n)];
      ++g.planned;
      if (present.count(job.key())) ++g.present;
    }
    for (const auto& g : all)
      if (g.present < g.planned) gaps.push_back(g);
  }
  return gaps;
}

std::string percent(std::size_t part, std::size_t whole) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", whole ? 100.0 * static_cast<double>(part) / static_cast<double>(whole) : 0.0);
  return buf;
}

std::string gap_text(const ShardGap& g) {
  return std::to_string(g.index) + "/" + std::to_string(g.count) + " (" + (g.file_seen ? "" : "no file, ") +
         std::to_string(g.planned - g.present) + " of " + std::to_string(g.planned) + " missing)";
}

std::string gaps_text(const std::vector<ShardGap>& gaps) {
  std::string out;
  for (const auto& g : gaps) out += (out.empty() ? "" : ", ") + gap_text(g);
  return out;
}

}  // namespace

Completeness sweep_completeness(const std::vector<json>& headers, const std::set<std::string>& present) {
  Completeness c;
  std::vector<EpisodeJob> jobs;  // union of the headers' plans, first occurrence kept
  std::set<std::string> planned;
  std::set<std::string> described;  // sweeps already planned (shards of one sweep share them)
  std::vector<Shard> named;
  for (const auto& header : headers) {
    const auto shards = shards_named(header);
    named.insert(named.end(), shards.begin(), shards.end());
    SweepOptions options;
    try {
      options = options_from_header(header);
      const json& s = header["sweep"];
      const std::string id = json{s["worlds"], s["planners"], s["speeds"], s["trials"], s["seed"]}.dump();
      if (!described.insert(id).second) continue;
      const SweepPlan plan = plan_sweep(options);
      // A directory of worlds that changed since the sweep would plan other episodes: say so rather
      // than report the wrong ones as missing.
      if (s.contains("episodes") && s["episodes"].is_number_unsigned() && s["episodes"].get<std::size_t>() != plan.all.size())
        throw std::invalid_argument("its worlds now expand to " + std::to_string(plan.all.size()) + " episodes, the header says " +
                                    std::to_string(s["episodes"].get<std::size_t>()));
      for (const auto& job : plan.all)
        if (planned.insert(job.key()).second) jobs.push_back(job);
    } catch (const std::exception& e) {
      c.unknown_reason = "a header's sweep cannot be planned again: " + std::string(e.what());
      return c;
    }
  }
  if (headers.empty()) {
    c.unknown_reason = "no header";
    return c;
  }
  c.known = true;
  c.planned = planned.size();
  for (const auto& key : present) (planned.count(key) ? c.present : c.unplanned) += 1;
  for (const auto& job : jobs)
    if (!present.count(job.key())) c.missing.push_back(job.key());
  c.gaps = shard_gaps(jobs, present, named);
  return c;
}

std::string completeness_text(const Completeness& c, std::size_t max_keys) {
  if (!c.known) return "Completeness not known: " + c.unknown_reason + ".";
  std::string out;
  if (c.missing.empty()) {
    out = "Complete: all " + std::to_string(c.planned) + " planned episodes are present.";
  } else {
    out = "Incomplete: " + std::to_string(c.present) + " of " + std::to_string(c.planned) + " planned episodes are present (" +
          percent(c.present, c.planned) + "); " + std::to_string(c.missing.size()) +
          " missing, so the tables below cover only part of the sweep.";
    if (!c.gaps.empty()) out += " Incomplete shards: " + gaps_text(c.gaps) + "; rerun them with the same command (they resume).";
    const std::size_t n = std::min(max_keys, c.missing.size());
    out += " Missing episodes (world|planner|speed|trial|seed): ";
    for (std::size_t i = 0; i < n; ++i) out += (i ? ", " : "") + c.missing[i];
    if (n < c.missing.size()) out += " and " + std::to_string(c.missing.size() - n) + " more";
    out += ".";
  }
  if (c.unplanned)
    out += " " + std::to_string(c.unplanned) + " episode(s) belong to no sweep the headers describe (appended with other options).";
  return out;
}

std::string completeness_line(const Completeness& c) {
  if (!c.known) return "completeness not known (" + c.unknown_reason + ")";
  std::string out = std::string(c.missing.empty() ? "complete: " : "incomplete: ") + std::to_string(c.present) + " of " +
                    std::to_string(c.planned) + " planned episodes";
  if (!c.missing.empty()) out += ", " + std::to_string(c.missing.size()) + " missing";
  if (!c.gaps.empty()) out += "; incomplete shards: " + gaps_text(c.gaps);
  return out;
}

}  // namespace ddpnav
