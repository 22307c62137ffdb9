#include "io/reference_csv.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <vector>

namespace pam::io {

std::unique_ptr<math::TableReference> load_reference_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CsvError("cannot open trajectory file " + path);
  std::vector<std::vector<double>> cols;
  std::string line;
  std::size_t line_no = 0, width = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    std::vector<double> values;
    bool numeric = true;
    for (const auto& c : cells) {
      std::size_t used = 0;
      double v = 0.0;
      try {
        v = std::stod(c, &used);
      } catch (const std::exception&) {
        numeric = false;
        break;
      }
      while (used < c.size() && std::isspace(static_cast<unsigned char>(c[used]))) ++used;
      if (used != c.size()) {
        numeric = false;
        break;
      }
      values.push_back(v);
    }
    if (!numeric) {
      if (width == 0 && cols.empty()) continue;  // the header
      throw CsvError(path + ":" + std::to_string(line_no) + ": not a number in '" + line + "'");
    }
    if (width == 0) {
      width = values.size();
      if (width < 2 || width > 4)
        throw CsvError(path + ":" + std::to_string(line_no) +
                       ": expected 2 to 4 columns (time, angle[, velocity[, acceleration]]), got " +
                       std::to_string(width));
      cols.assign(width, {});
    }
    if (values.size() != width)
      throw CsvError(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(width) + " columns, got " +
                     std::to_string(values.size()));
    for (std::size_t i = 0; i < width; ++i) cols[i].push_back(values[i]);
  }
  if (cols.empty()) throw CsvError(path + ": no data rows");
  try {
    return std::make_unique<math::TableReference>(cols[0], cols[1], width > 2 ? cols[2] : std::vector<double>{},
                                                  width > 3 ? cols[3] : std::vector<double>{});
  } catch (const std::invalid_argument& ex) {
    throw CsvError(path + ": " + ex.what());
  }
}

}  // namespace pam::io
