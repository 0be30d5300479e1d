#include <pfem_cut/core/command_line.h>
#include <pfem_cut/base/checked_output.h>
#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/mpi_ranks.h>
#include <pfem_cut/base/string_lists.h>
#include <pfem_cut/core/shared_libraries.h>
#include <pfem_cut/core/simulator.h>
#include <pfem_cut/output/checkpoint.h>

#include <deal.II/base/parameter_handler.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace pfem_cut
{
  namespace
  {
    const char *usage =
      "usage: pfem_cut FILE.prm [--set \"Section/Subsection/Name=value\"]...\n"
      "       pfem_cut --resume DIR [--set ...]   (continue from the newest checkpoint in DIR)\n"
      "       pfem_cut --print-parameters [FILE.prm] [--set ...]   (every parameter, documented, as a\n"
      "              runnable .prm; with the plugins that FILE.prm or --set name in\n"
      "              'Additional shared libraries')\n"
      "       pfem_cut --help\n"
      "Exit codes: 0 success, 1 the run failed (see log.txt), 2 bad input,\n"
      "            130/143 stopped by SIGINT/SIGTERM (a checkpoint was written).\n";

    /// Applies "A/B/Name=value" to prm; throws InputError when unknown.
    void
    apply_override(ParameterHandler &prm, const std::string &assignment)
    {
      const auto eq = assignment.find('=');
      require_input(eq != std::string::npos, assignment, "--set needs 'Section/Name=value'");
      std::string path  = assignment.substr(0, eq);
      std::string value = assignment.substr(eq + 1);
      std::vector<std::string> parts;
      std::size_t              start = 0, slash;
      while ((slash = path.find('/', start)) != std::string::npos)
        {
          parts.push_back(path.substr(start, slash - start));
          start = slash + 1;
        }
      const std::string name = path.substr(start);
      for (const auto &s : parts)
        prm.enter_subsection(s);
      try
        {
          prm.set(name, value);
        }
      catch (...)
        {
          for (std::size_t i = 0; i < parts.size(); ++i)
            prm.leave_subsection();
          throw InputError(path, "unknown parameter or invalid value '" + value + "' (from --set)");
        }
      for (std::size_t i = 0; i < parts.size(); ++i)
        prm.leave_subsection();
    }

    /// Throws InputError unless `file` is text with at least one statement:
    /// an empty file (e.g. truncated to nothing) would silently run the
    /// defaults, and a control character (a binary file) would cut deal.II's
    /// error message short at a NUL byte.
    void
    check_parameter_text(const std::string &file)
    {
      std::ifstream in(file);
      bool          statements = false;
      unsigned int  number     = 0;
      for (std::string line; std::getline(in, line);)
        {
          ++number;
          for (const unsigned char c : line)
            require_input(c >= 0x20 || c == '\t' || c == '\r', "parameter file",
                          "Line <" + std::to_string(number) + "> contains the control character " +
                            std::to_string(int(c)) + " (not a text file?)");
          const auto first = line.find_first_not_of(" \t\r");
          statements |= first != std::string::npos && line[first] != '#';
        }
      require_input(statements, "parameter file", "sets no parameter (it is empty or only comments)");
    }

    /// What the command line asks for.
    struct Arguments
    {
      std::string              file, resume;
      std::vector<std::string> overrides;
      bool                     print = false, help = false;
    };

    /// Parses the arguments; returns false (with `error`) on bad use.
    bool
    parse_arguments(const std::vector<std::string> &args, Arguments &a, std::string &error)
    {
      for (std::size_t i = 0; i < args.size(); ++i)
        {
          if (args[i] == "--help" || args[i] == "-h")
            a.help = true;
          else if (args[i] == "--print-parameters")
            a.print = true;
          else if (args[i] == "--set" && i + 1 < args.size())
            a.overrides.push_back(args[++i]);
          else if (args[i] == "--resume" && i + 1 < args.size())
            a.resume = args[++i];
          else if (args[i].rfind("--", 0) == 0)
            error = "pfem_cut: unknown option '" + args[i] + "'\n" + usage;
          else if (a.file.empty())
            a.file = args[i];
          else
            error = "pfem_cut: only one parameter file, got '" + a.file + "' and '" + args[i] + "'\n";
          if (!error.empty())
            return false;
        }
      if (!a.file.empty() && !a.resume.empty())
        error = "pfem_cut: a parameter file or --resume DIR, not both\n";
      return error.empty();
    }

    /// The newest checkpoint in `directory` that can be read (an unreadable
    /// one is skipped with a warning); throws InputError if there is none.
    std::filesystem::path
    resumable_checkpoint(const std::string &directory, CheckpointHeader &header)
    {
      require_input(std::filesystem::is_directory(directory), "--resume", "no such folder");
      for (const auto &file : checkpoints_in(directory))
        try
          {
            header = read_checkpoint_header(file);
            return file;
          }
        catch (const std::exception &e)
          {
            std::cerr << "pfem_cut: skipping " << file.string() << ": " << e.what() << std::endl;
          }
      throw InputError("--resume", "no checkpoint (checkpoint-NNNNN.h5) in this folder");
    }

    /// Where the scene comes from: a parameter file, or the newest
    /// checkpoint of the --resume folder (its header holds the parameters).
    struct SceneSource
    {
      std::filesystem::path checkpoint;
      CheckpointHeader      header;
    };

    SceneSource
    locate_scene(const Arguments &a)
    {
      SceneSource scene;
      if (!a.resume.empty())
        scene.checkpoint = resumable_checkpoint(a.resume, scene.header);
      return scene;
    }

    /// "Additional shared libraries" as the scene sets it: in the parameter
    /// file or the checkpoint, then by --set (the last one wins, as in
    /// apply_override).
    std::string
    named_shared_libraries(const Arguments &a, const SceneSource &scene)
    {
      std::string list = !a.resume.empty() ? shared_libraries_in_text(scene.header.parameters) :
                         !a.file.empty()   ? shared_libraries_in_file(a.file) :
                                             "";
      const std::string key = std::string(shared_libraries_parameter) + "=";
      for (const auto &o : a.overrides)
        if (o.rfind(key, 0) == 0)
          list = o.substr(key.size());
      return list;
    }

    /// Reads the scene: the parameter file, or the parameters stored in the
    /// checkpoint to resume from (whose output directory is the --resume
    /// folder); then the --set overrides.
    void
    read_scene(ParameterHandler &prm, const Arguments &a, const SceneSource &scene)
    {
      if (!a.resume.empty())
        {
          prm.parse_input_from_string(scene.header.parameters, "checkpoint", false);
          prm.enter_subsection("Output");
          prm.set("Output directory", a.resume);
          prm.leave_subsection();
        }
      else
        {
          if (!std::filesystem::exists(a.file))
            throw InputError("parameter file", "no such parameter file");
          check_parameter_text(a.file);
          try
            {
              prm.parse_input(a.file, "", false, false);
            }
          catch (const std::exception &e)
            {
              throw InputError("parameter file", exception_essence(e.what()));
            }
        }
      for (const auto &o : a.overrides)
        apply_override(prm, o);
    }

    /// Loads the scene's plugins, declares every parameter (the plugins'
    /// included), then prints them (--print-parameters) or reads the scene
    /// and runs it.
    int
    load_and_run(const Arguments &a)
    {
      const SceneSource              scene     = locate_scene(a);
      const std::vector<std::string> libraries = load_shared_libraries(named_shared_libraries(a, scene));
      ParameterHandler               prm;
      declare_all_parameters(prm);
      if (a.print)
        {
          if (!libraries.empty())
            set_shared_libraries(prm, libraries);
          if (is_output_rank())
            prm.print_parameters(std::cout, ParameterHandler::PRM);
          return 0;
        }
      read_scene(prm, a, scene);
      if (!libraries.empty())
        set_shared_libraries(prm, libraries);
      return run_scene(prm, scene.checkpoint);
    }
  } // namespace

  int
  main_program(int argc, char **argv)
  {
    // Every rank reads the same input and finds the same errors: rank 0
    // reports them. An exception of one rank alone is reported by it.
    std::ostream null_stream(nullptr);
    std::ostream &out = is_output_rank() ? std::cout : null_stream;
    std::ostream &err = is_output_rank() ? std::cerr : null_stream;
    const std::string rank_prefix = n_ranks() > 1 ? "rank " + std::to_string(this_rank()) + ": " : "";
    Arguments   a;
    std::string error;
    if (!parse_arguments(std::vector<std::string>(argv + 1, argv + argc), a, error))
      {
        err << error;
        return 2;
      }
    if (a.help)
      {
        out << usage;
        return 0;
      }
    if (!a.print && a.file.empty() && a.resume.empty())
      {
        err << usage;
        return 2;
      }
    const std::string source = !a.resume.empty() ? a.resume : !a.file.empty() ? a.file : "the command line";
    try
      {
        return load_and_run(a);
      }
    catch (const InputError &e)
      {
        err << "pfem_cut: error in " << source << ": " << e.what() << std::endl;
        return 2;
      }
    catch (const UnrecoverableWriteError &e)
      {
        err << "pfem_cut: error in " << source << ": " << e.what() << std::endl;
        std::_Exit(1);
      }
    catch (const std::exception &e)
      {
        // One write: on several ranks mpirun's own lines must not cut it.
        std::cerr << ("pfem_cut: " + rank_prefix + "error in " + source + ": " + exception_essence(e.what()) + "\n")
                  << std::flush;
        // An error of this rank alone (e.g. rank 0 cannot reopen an output
        // file): the others wait for it in a collective, and MPI_Finalize
        // would wait for them. End the whole job.
        if (n_ranks() > 1)
          MPI_Abort(MPI_COMM_WORLD, 1);
        return 1;
      }
  }
} // namespace pfem_cut
