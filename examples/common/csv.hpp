#pragma once
// Measured series of the example programs: CSV files of numbers under comment lines and a
// header line.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <fstream>
#include <istream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace examples {

/// The rows of a CSV file of numbers: the first `columns` comma-separated numbers of each line,
/// skipping empty lines, lines starting with '#' (comments) or a letter (a header line), and
/// lines with fewer numbers; further fields are ignored.
inline std::vector<std::vector<double>> read_csv_rows(std::istream& in, std::size_t columns) {
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || std::isalpha(static_cast<unsigned char>(line[0])))
      continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<double> row(columns);
    bool complete = true;
    for (auto& v : row) complete = complete && bool(fields >> v);
    if (complete) rows.push_back(std::move(row));
  }
  return rows;
}

/// read_csv_rows of the file at path; throws std::runtime_error ("cannot read measured data
/// <path>") when it cannot be opened.
inline std::vector<std::vector<double>> read_csv_rows(const std::string& path,
                                                      std::size_t columns) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read measured data " + path);
  return read_csv_rows(in, columns);
}

}  // namespace examples
