// pam-memory list | export | delete | verify: the store's tools, straight on the database file (no
// DDS, no experiment; a database that does not exist is an error, not a new empty file). Output
// and errors go to the streams given; returns the exit code (0 done, 1 nothing of that name or a
// damaged iteration found, 2 a missing argument).
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace pam::services {

struct StoreToolArgs {
  std::string command;  // list, export, delete, verify
  std::string database;
  std::int64_t lineage = 0;     // --lineage (list: also its iterations)
  std::uint32_t iteration = 0;  // --iteration (export; 0: the latest)
  std::string out;              // --out (export; default lineage_L_iteration_K.csv)
};

bool is_store_tool_command(const std::string& word);
int run_store_tool(const StoreToolArgs& a, std::ostream& out, std::ostream& err);

}  // namespace pam::services
