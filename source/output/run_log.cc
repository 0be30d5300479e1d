#include <pfem_cut/output/run_log.h>
#include <pfem_cut/base/checked_output.h>

#include <iostream>
#include <regex>
#include <vector>

namespace pfem_cut
{
  RunLog::RunLog(bool quiet)
    : quiet(quiet)
  {}

  void
  RunLog::open(const std::filesystem::path &path, bool append)
  {
    this->path = path;
    file.open(path, append ? std::ios::app : std::ios::out);
    require_written(file, path);
  }

  void
  RunLog::operator()(const std::string &line) const
  {
    if (file.is_open())
      {
        file << line << std::endl;
        require_written(file, path);
      }
    if (!quiet)
      std::cout << line << std::endl;
  }

  unsigned int
  remove_stale_snapshots(const std::filesystem::path &directory)
  {
    namespace fs = std::filesystem;
    static const std::regex own(
      R"((fields|cells|nodes|tool)-[0-9]{5}\.(vtu|csv|h5)|fields\.(pvd|xdmf)|tool\.pvd|forces\.h5|failed_remesh\.txt|newton_trace\.csv)");
    std::vector<fs::path> remove;
    for (const auto &entry : fs::directory_iterator(directory))
      if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), own))
        remove.push_back(entry.path());
    unsigned int removed = 0;
    for (const auto &path : remove)
      removed += fs::remove(path);
    return removed;
  }
} // namespace pfem_cut
