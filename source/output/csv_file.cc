#include <pfem_cut/output/csv_file.h>

#include <stdexcept>
#include <string>

namespace pfem_cut
{
  std::ofstream
  open_csv(const std::filesystem::path &file, std::uintmax_t keep_bytes)
  {
    if (keep_bytes == 0)
      return std::ofstream(file);
    const std::uintmax_t size = std::filesystem::exists(file) ? std::filesystem::file_size(file) : 0;
    if (size < keep_bytes)
      throw std::runtime_error("cannot continue " + file.string() + ": it has " + std::to_string(size) +
                               " bytes, the checkpoint needs " + std::to_string(keep_bytes));
    std::filesystem::resize_file(file, keep_bytes);
    std::ofstream out(file, std::ios::app);
    // tellp() reports the end (the bytes a later checkpoint keeps) before
    // the first append too.
    out.seekp(0, std::ios::end);
    return out;
  }
} // namespace pfem_cut
