#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/base/input_error.h>

#include <deal.II/base/config.h>

#ifdef DEAL_II_WITH_HDF5
#  include <hdf5.h>
#endif

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <system_error>

namespace pfem_cut
{
  namespace fs = std::filesystem;

  namespace
  {
    [[noreturn]] void
    throw_write_error(const fs::path &file, int error, const std::string &reason = "")
    {
      // Only a regular file is removed: never a device or what a link points to.
      std::error_code ignored;
      const bool      removable = fs::symlink_status(file, ignored).type() == fs::file_type::regular;
      if (removable)
        fs::remove(file, ignored);
      const std::string why = !reason.empty() ? reason : error != 0 ? std::strerror(error) : "write failed";
      throw std::runtime_error("cannot write " + file.string() + ": " + why +
                               (removable ? " (incomplete file removed)" : ""));
    }

    /// The nearest ancestor of `path` that exists ("." for a relative path
    /// none of whose parents exists).
    fs::path
    existing_ancestor(const fs::path &path)
    {
      std::error_code ec;
      fs::path        p = path;
      while (!p.empty() && !fs::exists(p, ec))
        p = p.parent_path();
      return p.empty() ? fs::path(".") : p;
    }

#ifdef DEAL_II_WITH_HDF5
    herr_t
    innermost_message(unsigned int, const H5E_error2_t *error, void *data)
    {
      auto *message = static_cast<std::string *>(data);
      if (message->empty() && error->desc != nullptr)
        *message = error->desc;
      return 0;
    }

    /// HDF5's automatic error handler: keeps the innermost message of the
    /// first error stack, prints nothing.
    herr_t
    capture_error(hid_t stack, void *data)
    {
      auto *first = static_cast<std::string *>(data);
      if (first->empty())
        {
          std::string message;
          H5Ewalk2(stack, H5E_WALK_UPWARD, innermost_message, &message);
          *first = message.empty() ? "HDF5 error" : message;
        }
      return 0;
    }
#endif

    /// Sends file descriptor 2 to a temporary file while it lives: the MPI-IO
    /// layer under HDF5 prints its own error lines there.
    class StderrCapture
    {
    public:
      StderrCapture()
        : saved(::dup(2))
        , file(std::tmpfile())
      {
        std::fflush(stderr);
        const int target = file != nullptr ? ::fileno(file) : ::open("/dev/null", O_WRONLY);
        if (saved >= 0 && target >= 0)
          ::dup2(target, 2);
        if (file == nullptr && target >= 0)
          ::close(target);
      }
      ~StderrCapture()
      {
        std::fflush(stderr);
        if (saved >= 0)
          {
            ::dup2(saved, 2);
            ::close(saved);
          }
        if (file != nullptr)
          std::fclose(file);
      }
      /// The reason at the end of the first captured line ("...: No space
      /// left on device"), or "".
      std::string
      reason() const
      {
        if (file == nullptr)
          return "";
        std::fflush(stderr);
        std::rewind(file);
        char line[512] = {};
        if (std::fgets(line, sizeof(line), file) == nullptr)
          return "";
        std::string text(line);
        while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
          text.pop_back();
        const auto colon = text.rfind(':');
        return colon == std::string::npos ? text : text.substr(colon + 1);
      }

    private:
      int   saved;
      FILE *file;
    };
  } // namespace

  void
  check_output_directory(const std::string &directory)
  {
    const std::string parameter = "Output/Output directory";
    const fs::path    target(directory);
    const fs::path    ancestor = existing_ancestor(target);
    std::error_code   ec;
    require_input(fs::is_directory(ancestor, ec), parameter,
                  "cannot create '" + directory + "': '" + ancestor.string() + "' is not a folder");
    // Permission bits do not stop root, and a read-only mount or /proc
    // refuses what access() allows: only creating something tells.
    const fs::path probe = ancestor / (".pfem_cut_write_test_" + std::to_string(::getpid()));
    errno                = 0;
    const bool created   = ::mkdir(probe.c_str(), 0700) == 0;
    const int  error     = errno;
    if (created)
      ::rmdir(probe.c_str());
    require_input(created, parameter,
                  "cannot write in '" + ancestor.string() + "' (for '" + directory + "'): " + std::strerror(error));
  }

  // errno is read, not reset: a failed write leaves its reason there (ENOSPC
  // on a full disk) and a stream that has failed does not write again.
  void
  require_written(std::ostream &stream, const fs::path &file)
  {
    stream.flush();
    if (!stream)
      throw_write_error(file, errno);
  }

  void
  write_file_checked(const fs::path &file, const std::function<void(std::ostream &)> &write)
  {
    std::ofstream stream(file);
    try
      {
        write(stream);
      }
    catch (...)
      {
        // deal.II's writers throw ExcIO when the stream fails.
        const int error = errno;
        stream.close();
        throw_write_error(file, error);
      }
    close_written(stream, file);
  }

  void
  close_written(std::ofstream &stream, const fs::path &file)
  {
    const bool written = static_cast<bool>(stream.flush());
    const int  error   = errno;
    stream.close();
    if (!written || stream.fail())
      throw_write_error(file, written ? errno : error);
  }

  void
  write_hdf5_checked(const fs::path &file, const std::function<void()> &write)
  {
    std::string error, reason;
    {
      StderrCapture captured;
#ifdef DEAL_II_WITH_HDF5
      H5E_auto2_t previous_handler = nullptr;
      void       *previous_data    = nullptr;
      H5Eget_auto2(H5E_DEFAULT, &previous_handler, &previous_data);
      H5Eset_auto2(H5E_DEFAULT, capture_error, &error);
#endif
      try
        {
          write();
        }
      catch (...)
        {
          if (error.empty())
            error = "the HDF5 writer failed";
        }
#ifdef DEAL_II_WITH_HDF5
      H5Eset_auto2(H5E_DEFAULT, previous_handler, previous_data);
#endif
      reason = captured.reason();
    }
    if (error.empty())
      return;
    try
      {
        throw_write_error(file, 0, error + (reason.empty() ? "" : " (" + reason + ")"));
      }
    catch (const std::runtime_error &e)
      {
        throw UnrecoverableWriteError(e.what());
      }
  }
} // namespace pfem_cut
