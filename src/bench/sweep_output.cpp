#include "bench/sweep_output.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bench/config_hash.hpp"
#include "bench/sweep_file.hpp"

namespace ddpnav {
namespace {

std::string errno_text() { return std::strerror(errno); }

// `content` ends at a newline: open_or_resume cut a partial last line before.
ExistingFile parse_existing(const std::string& content, const std::string& path) {
  ExistingFile existing;
  for_each_sweep_line(content, path, "; refusing to append to a damaged file", [&](SweepLine& line) {
    if (existing.header.is_null()) {
      if (line.type != "header" || !line.json.contains("config_hash"))
        throw SweepFileError(path + ": exists but is not a ddpnav bench file (its first line is no header); "
                             "refusing to append (choose another --out)");
      existing.header = std::move(line.json);
      return;
    }
    if (line.type != "episode") return;
    const std::string key = episode_key(line, path);
    existing.keys.insert(key);
    existing.success[key] = line.json.contains("status") && line.json["status"] == "success";
  });
  return existing;
}

// One line: the first few differences; --verbose lists them all on `err` first.
[[noreturn]] void refuse_other_configuration(const SweepOptions& options, const nlohmann::json& header,
                                             const nlohmann::json& configuration, const std::string& old_hash,
                                             const std::string& hash, std::ostream& err) {
  const auto diffs = configuration_differences(header.value("config", nlohmann::json::object()), configuration);
  std::string msg = options.out_path + " was written with configuration " + old_hash + " (version " +
                    header.value("version", std::string("?")) + "), this run's is " + hash + " (version " +
                    options.program_version + "); refusing to mix them in one file (use another --out, or the "
                    "same --config-dir and --set options): ";
  if (diffs.empty()) msg += "only the program version differs";
  constexpr std::size_t kShown = 3;
  for (std::size_t i = 0; i < diffs.size() && i < kShown; ++i) msg += (i ? "; " : "") + one_line(diffs[i], 120);
  if (diffs.size() > kShown)
    msg += "; and " + std::to_string(diffs.size() - kShown) + " more difference(s)" +
           (options.verbose ? " (listed above)" : " (--verbose lists them all)");
  if (options.verbose)
    for (const auto& d : diffs) err << "bench: configuration difference: " << one_line(d, 500) << '\n';
  throw SweepFileError(msg);
}

// Same configuration but another product (e.g. a wrong --shard in a job array): the episodes are
// still valid and merge correctly, but the file's header no longer describes them all. Say so.
void warn_other_sweep_options(const SweepOptions& options, const nlohmann::json& header, const nlohmann::json& sweep,
                              std::ostream& err) {
  const nlohmann::json old_sweep = header.value("sweep", nlohmann::json::object());
  std::string differing;
  for (const char* k : {"worlds", "planners", "speeds", "trials", "seed", "shard"})
    if (old_sweep.value(k, nlohmann::json()) != sweep[k]) differing += std::string(differing.empty() ? "" : ", ") + k;
  if (!differing.empty())
    err << "bench: warning: " << options.out_path << " was started with other sweep options (" << differing
        << "); appending this run's episodes to it\n";
}

}  // namespace

SweepWriter::SweepWriter(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw SweepFileError(path + ": cannot open for writing: " + errno_text());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd_);
    if (e == EWOULDBLOCK) throw SweepFileError(path + ": another process is writing this file (a sweep is running)");
    throw SweepFileError(path + ": cannot lock: " + std::strerror(e));
  }
}

SweepWriter::~SweepWriter() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the lock
}

std::string SweepWriter::read_all() const {
  std::string content;
  char buf[1 << 16];
  off_t offset = 0;
  while (true) {
    const ssize_t n = ::pread(fd_, buf, sizeof buf, offset);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw SweepFileError(path_ + ": read failed: " + errno_text());
    }
    if (n == 0) break;
    content.append(buf, static_cast<std::size_t>(n));
    offset += n;
  }
  return content;
}

void SweepWriter::truncate(std::size_t size) {
  if (::ftruncate(fd_, static_cast<off_t>(size)) != 0) throw SweepFileError(path_ + ": cannot truncate: " + errno_text());
}

void SweepWriter::write_line(const std::string& line) {
  struct stat st {};
  const off_t line_start = ::fstat(fd_, &st) == 0 ? st.st_size : -1;  // O_APPEND: the line goes at the end
  const char* p = line.data();
  std::size_t left = line.size();
  while (left > 0) {  // a regular file takes it in one call; the loop only covers EINTR/short writes
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = errno_text();
      const bool cut = line_start >= 0 && ::ftruncate(fd_, line_start) == 0;  // else a resume truncates it
      throw SweepFileError(path_ + ": write failed: " + why + (cut ? "" : " (a partial last line is left)"));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

SweepOutput open_or_resume(const SweepOptions& options, const nlohmann::json& configuration, const std::string& hash,
                           const nlohmann::json& sweep, std::ostream& err) {
  const std::filesystem::path parent = std::filesystem::path(options.out_path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) throw SweepFileError(options.out_path + ": cannot create the directory " + parent.string() + ": " + ec.message());
  }
  SweepOutput out;
  out.writer = std::make_unique<SweepWriter>(options.out_path);
  std::string content = out.writer->read_all();
  const std::size_t last_newline = content.rfind('\n');
  const std::size_t keep = last_newline == std::string::npos ? 0 : last_newline + 1;
  out.truncated_bytes = content.size() - keep;
  if (out.truncated_bytes > 0) {
    out.writer->truncate(keep);
    content.resize(keep);
  }
  out.existing = parse_existing(content, options.out_path);
  const nlohmann::json& header = out.existing.header;
  if (header.is_null()) {
    const nlohmann::json fresh = {{"type", "header"},      {"format", kSweepFileFormat}, {"version", options.program_version},
                                  {"config", configuration}, {"config_hash", hash},        {"sweep", sweep}};
    out.writer->write_line(fresh.dump() + "\n");
    return out;
  }
  const std::string old_hash = header["config_hash"].is_string() ? header["config_hash"].get<std::string>() : "?";
  if (old_hash != hash) refuse_other_configuration(options, header, configuration, old_hash, hash, err);
  warn_other_sweep_options(options, header, sweep, err);
  return out;
}

}  // namespace ddpnav
