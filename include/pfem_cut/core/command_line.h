#pragma once

namespace pfem_cut
{
  /**
   * The command line of pfem_cut:
   *   pfem_cut FILE.prm [--set "Section/Name=value"]...
   *   pfem_cut --print-parameters    pfem_cut --help
   * Returns the exit code: 0 success, 1 a failed run, 2 bad input.
   */
  int main_program(int argc, char **argv);
} // namespace pfem_cut
