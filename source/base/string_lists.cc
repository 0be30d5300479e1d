#include <pfem_cut/base/input_error.h>
#include <pfem_cut/base/string_lists.h>

#include <deal.II/base/utilities.h>

#include <cmath>
#include <sstream>

namespace pfem_cut
{
  std::vector<std::pair<unsigned int, std::string>>
  parse_id_list(const std::string &text, const std::string &parameter)
  {
    std::vector<std::pair<unsigned int, std::string>> list;
    for (const std::string &entry : dealii::Utilities::split_string_list(text, ';'))
      {
        const auto colon = entry.find(':');
        require_input(colon != std::string::npos, parameter,
                      "entry '" + entry + "' is not of the form 'id: value'");
        const std::string id = dealii::Utilities::trim(entry.substr(0, colon));
        unsigned int      value = 0;
        try
          {
            const int i = dealii::Utilities::string_to_int(id);
            require_input(i >= 0 && i < 255, parameter, "boundary id '" + id + "' out of range");
            value = i;
          }
        catch (const InputError &)
          {
            throw;
          }
        catch (...)
          {
            throw InputError(parameter, "boundary id '" + id + "' is not an integer");
          }
        list.emplace_back(value, dealii::Utilities::trim(entry.substr(colon + 1)));
      }
    return list;
  }

  std::vector<double>
  parse_doubles(const std::string &text, const std::string &parameter)
  {
    std::string s = text;
    for (char &c : s)
      if (c == ',')
        c = ' ';
    std::istringstream in(s);
    std::vector<double> values;
    std::string         token;
    while (in >> token)
      {
        try
          {
            std::size_t used = 0;
            values.push_back(std::stod(token, &used));
            require_input(used == token.size(), parameter, "'" + token + "' is not a number");
            // std::stod reads "nan" and "inf": no physical value here is either.
            require_input(std::isfinite(values.back()), parameter, "'" + token + "' is not a finite number");
          }
        catch (const InputError &)
          {
            throw;
          }
        catch (...)
          {
            throw InputError(parameter, "'" + token + "' is not a number");
          }
      }
    return values;
  }

  std::string
  exception_essence(const std::string &what)
  {
    std::string out;
    std::size_t pos = what.find("Additional information:");
    std::string text = pos == std::string::npos ? what : what.substr(pos + 23);
    const std::size_t stack = text.find("Stacktrace");
    if (stack != std::string::npos)
      text = text.substr(0, stack);
    for (char c : text)
      out += (c == '\n' ? ' ' : c);
    while (out.find("  ") != std::string::npos)
      out.replace(out.find("  "), 2, " ");
    while (!out.empty() && (out.front() == ' ' || out.front() == '-'))
      out.erase(out.begin());
    while (!out.empty() && (out.back() == ' ' || out.back() == '-'))
      out.pop_back();
    // A huge value would push the entry's name past the cut below.
    std::istringstream words(out);
    std::string        shortened;
    for (std::string word; words >> word;)
      shortened += (shortened.empty() ? "" : " ") +
                   (word.size() > 200 ? word.substr(0, 20) + "...(" + std::to_string(word.size()) + " characters)" :
                                        word);
    return shortened.size() > 400 ? shortened.substr(0, 400) + "..." : shortened;
  }
} // namespace pfem_cut
