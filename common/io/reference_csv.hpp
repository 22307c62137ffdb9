// Reads a user trajectory from CSV: a header line, then time[s],angle[rad] and optionally
// velocity[rad/s] and acceleration[rad/s^2] columns.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "math/reference.hpp"

namespace pam::io {

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws CsvError naming the file and line of the first problem.
std::unique_ptr<math::TableReference> load_reference_csv(const std::string& path);

}  // namespace pam::io
