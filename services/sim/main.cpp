// pam-sim entry point: parse flags, run, report. See sim_cli.hpp.
#include <exception>
#include <iostream>

#include "services/sim/sim_cli.hpp"

int main(int argc, char** argv) {
  try {
    pam::services::SimOptions options;
    int code = 0;
    if (!pam::services::parse_sim_options(argc, argv, options, code)) return code;
    return pam::services::run_sim(options, std::cout, std::cerr);
  } catch (const std::exception& e) {
    std::cerr << "pam-sim: " << e.what() << "\n";
    return pam::services::kError;
  }
}
