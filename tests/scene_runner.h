// Helpers for tests that run a scene through the real command line and read
// what it wrote (statistics.csv, summary.json).
#pragma once

#include <pfem_cut/core/command_line.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace pfem_cut::testing
{
  /// Runs `pfem_cut SOURCE/file --set o1 --set o2 ...` quietly into `out`;
  /// returns the exit code.
  inline int
  run_scene(const std::string &file, const std::string &out, std::vector<std::string> overrides = {})
  {
    std::vector<std::string> args = {"pfem_cut", std::string(PFEM_CUT_SOURCE_DIR) + "/" + file};
    overrides.push_back("Output/Output directory=" + out);
    overrides.push_back("Output/Quiet=true");
    for (const auto &o : overrides)
      {
        args.push_back("--set");
        args.push_back(o);
      }
    std::vector<char *> argv;
    for (auto &a : args)
      argv.push_back(a.data());
    return main_program(argv.size(), argv.data());
  }

  /// A CSV file as named columns.
  struct Table
  {
    std::vector<std::string>         header;
    std::vector<std::vector<double>> rows;
    std::vector<double>
    column(const std::string &name) const
    {
      const auto          c = std::find(header.begin(), header.end(), name) - header.begin();
      std::vector<double> values;
      for (const auto &r : rows)
        values.push_back(r.at(c));
      return values;
    }
  };

  inline Table
  read_csv(const std::string &file)
  {
    Table         t;
    std::ifstream in(file);
    std::string   line;
    std::getline(in, line);
    std::stringstream hs(line);
    for (std::string h; std::getline(hs, h, ',');)
      t.header.push_back(h);
    while (std::getline(in, line))
      {
        std::stringstream   ls(line);
        std::vector<double> row;
        for (std::string v; std::getline(ls, v, ',');)
          row.push_back(std::stod(v));
        t.rows.push_back(row);
      }
    return t;
  }

  /// The numeric entries of a flat summary.json.
  inline std::map<std::string, double>
  read_summary(const std::string &dir)
  {
    std::ifstream                 in(dir + "/summary.json");
    std::map<std::string, double> values;
    std::string                   line;
    while (std::getline(in, line))
      {
        const auto q1 = line.find('"'), q2 = line.find('"', q1 + 1), colon = line.find(':', q2);
        if (q1 == std::string::npos || colon == std::string::npos)
          continue;
        try
          {
            values[line.substr(q1 + 1, q2 - q1 - 1)] = std::stod(line.substr(colon + 1));
          }
        catch (...)
          {
          }
      }
    return values;
  }
} // namespace pfem_cut::testing
