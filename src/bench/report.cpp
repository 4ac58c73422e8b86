#include "bench/report.hpp"

#include <cstdio>
#include <fstream>

#include "bench/completeness.hpp"
#include "bench/report_model.hpp"
#include "bench/sweep.hpp"
#include "bench/sweep_file.hpp"

namespace ddpnav {
namespace {

using namespace report_detail;

// Episodes, repeats, and the wall and compute time over all files.
std::string summary_text(const ReportInputs& in, std::size_t file_count) {
  const std::vector<Group>& groups = in.groups;
  const std::vector<FileInfo>& infos = in.infos;
  std::size_t total = 0, duplicates = 0;
  for (const auto& g : groups) {
    total += g.episodes.size();
    duplicates += g.duplicates;
  }
  std::optional<double> wall, compute, first, last, cpu;
  std::size_t cpu_episodes = 0;
  for (const auto& i : infos) {
    if (i.cpu_s) cpu = cpu.value_or(0.0) + *i.cpu_s;
    cpu_episodes += i.cpu_episodes;
    if (i.wall_s) wall = wall.value_or(0.0) + *i.wall_s;
    if (i.compute_s) compute = compute.value_or(0.0) + *i.compute_s;
    if (i.first_start) first = std::min(first.value_or(*i.first_start), *i.first_start);
    if (i.last_end) last = std::max(last.value_or(*i.last_end), *i.last_end);
  }
  std::string summary = std::to_string(total) + " episodes (distinct keys) from " + std::to_string(file_count) +
                        " file(s) in " + std::to_string(groups.size()) + " configuration(s)";
  if (duplicates) summary += "; " + std::to_string(duplicates) + " repeated episode line(s) from overlapping files were counted once";
  summary += ". Sweep wall time: " + duration_text(wall) +
             ", summed over files and over each run's span from its start to its last episode (a resumed sweep has "
             "several runs); first start to last episode: " +
             duration_text(first && last ? std::optional<double>(*last - *first) : std::nullopt) +
             "; compute time (sum of per-episode wall times): " + duration_text(compute) + ".";
  if (cpu && cpu_episodes > 0) {
    char per[64];
    std::snprintf(per, sizeof per, "%.4f", *cpu / static_cast<double>(cpu_episodes));
    summary += " CPU time (sum of per-episode worker-thread CPU times, " + std::to_string(cpu_episodes) +
               " episodes): " + duration_text(cpu) + ", " + per + " core-seconds per episode.";
  }
  return summary;
}

// Partial results (shards still running or failed) are reported too, saying what is missing.
void completeness_paragraphs(Document& doc, const std::vector<Group>& groups, ReportTexts& texts) {
  for (const auto& g : groups) {
    const Completeness c = sweep_completeness(g.headers, g.keys);
    const std::string who = groups.size() > 1 ? g.label + ": " : "";
    paragraph(doc, who + completeness_text(c));
    texts.complete = texts.complete && c.complete();
    texts.completeness += (texts.completeness.empty() ? "" : "; ") + who + completeness_line(c);
  }
}

void files_table(Document& doc, const std::vector<FileInfo>& infos) {
  Table files;
  files.header = {"file", "configuration", "shard", "episodes", "runs", "wall time", "compute time", "note"};
  for (const auto& i : infos) {
    std::string note;
    if (i.partial) note = "last line incomplete (still running or killed), ignored";
    if (i.missing_worlds) note += std::string(note.empty() ? "" : "; ") + std::to_string(i.missing_worlds) + " absent world(s) left out";
    files.rows.push_back({i.path, i.hash, i.shard, std::to_string(i.episodes), std::to_string(i.sessions), duration_text(i.wall_s),
                          duration_text(i.compute_s), note.empty() ? std::string(kDash) : note});
  }
  heading(doc, 2, "Files");
  table(doc, std::move(files));

}

// Tables I and II and the compute cost, per configuration.
void group_sections(Document& doc, const std::vector<Group>& groups, const ReportOptions& options) {
  for (const auto& g : groups) {
    const std::string suffix = groups.size() > 1 ? " — " + g.label : "";
    heading(doc, 2, "Table I: navigation performance per planner and speed" + suffix);
    if (groups.size() > 1) paragraph(doc, "Configuration " + g.hash + " (files: " + [&] {
      std::string s;
      for (const auto& f : g.files) s += (s.empty() ? "" : ", ") + f;
      return s;
    }() + ").");
    table(doc, table1(g));
    heading(doc, 2, "Table II: the " + std::to_string(options.hardest_worlds) + " hardest worlds" + suffix);
    table2(doc, g, options);
    compute_table(doc, g, suffix);
  }
}

}  // namespace

ReportTexts make_report(const std::vector<std::string>& paths, const ReportOptions& options) {
  if (paths.empty()) throw SweepFileError("report: no sweep files given");
  ReportInputs in = load_report_inputs(paths);
  std::vector<Group>& groups = in.groups;
  const std::vector<std::string> swept = find_swept_keys(groups);

  Document doc;
  heading(doc, 1, options.title);
  paragraph(doc, summary_text(in, paths.size()));
  ReportTexts texts;
  completeness_paragraphs(doc, groups, texts);
  paragraph(doc, "Definitions: success, collision and timeout are percentages of all episodes; avg time is the mean "
                 "traversal time (from 0.1 m of motion, as the BARN harness) of successful episodes; score is the mean "
                 "harness score over all episodes (success * OT / clip(AT, 2 OT, 8 OT), failures 0). Columns labelled \"" +
                     std::string(kPaper) + "\" are the paper's figures (Lu et al., Tables I, II, V), measured in Gazebo on "
                     "300 BARN worlds x 3 runs; ours come from the ddpnav simulator and are not the same experiment.");

  files_table(doc, in.infos);
  group_sections(doc, groups, options);
  heading(doc, 2, "Table V: swept parameter");
  std::vector<Group*> group_ptrs;
  for (auto& g : groups) group_ptrs.push_back(&g);
  table5(doc, group_ptrs, swept);

  Document html_doc = doc;
  for (const auto& g : groups) {
    html_doc.push_back({Block::Kind::h2, "Plots" + (groups.size() > 1 ? " — " + g.label : std::string()), {}});
    plots(html_doc, g);
  }
  paragraph(doc, "Plots (success and score against speed, episode time histograms) are in the HTML report.");
  texts.markdown = render_markdown(doc);
  texts.html = render_html(html_doc, options.title);
  return texts;
}

ReportTexts write_report(const std::vector<std::string>& files, const std::string& markdown_path, const std::string& html_path,
                         std::ostream& markdown_out, const ReportOptions& options) {
  const ReportTexts texts = make_report(files, options);
  auto write = [](const std::string& path, const std::string& content) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw SweepFileError(path + ": cannot open for writing");
    out << content;
    out.flush();
    if (!out) throw SweepFileError(path + ": write failed");
  };
  if (markdown_path.empty()) markdown_out << texts.markdown;
  else write(markdown_path, texts.markdown);
  if (!html_path.empty()) write(html_path, texts.html);
  return texts;
}

int report_main(const std::vector<std::string>& files, const std::string& markdown_path, const std::string& html_path,
                std::ostream& out, std::ostream& err, bool require_complete) {
  try {
    const ReportTexts texts = write_report(files, markdown_path, html_path, out);
    if (texts.complete) return kExitOk;
    err << "report: " << texts.completeness << '\n';
    return require_complete ? kExitFailure : kExitOk;
  } catch (const SweepFileError& e) {
    err << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const std::exception& e) {
    err << "error: " << e.what() << '\n';
    return kExitFailure;
  }
}

}  // namespace ddpnav
