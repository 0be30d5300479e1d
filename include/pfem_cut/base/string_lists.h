#pragma once

#include <string>
#include <utility>
#include <vector>

namespace pfem_cut
{
  /**
   * Parses "id: text; id: text; ..." (the format of the boundary-condition
   * and region parameters). Throws InputError naming `parameter` on a
   * malformed entry.
   */
  std::vector<std::pair<unsigned int, std::string>>
  parse_id_list(const std::string &text, const std::string &parameter);

  /// Splits on white space and commas, converting each token to a finite
  /// double; throws InputError naming `parameter` otherwise.
  std::vector<double>
  parse_doubles(const std::string &text, const std::string &parameter);

  /// What went wrong, from the text of a deal.II exception: its "Additional
  /// information", on one line, without the stack trace, at most 400
  /// characters.
  std::string
  exception_essence(const std::string &what);
} // namespace pfem_cut
