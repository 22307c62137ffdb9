#include "services/memory/store_tool.hpp"

#include <cstdio>
#include <ostream>

#include "math/profile_layout.hpp"
#include "store/profile_store.hpp"

namespace pam::services {

bool is_store_tool_command(const std::string& word) {
  return word == "list" || word == "export" || word == "delete" || word == "verify" || word == "restore";
}

namespace {

template <class... T>
std::string format(const char* f, T... args) {
  char buf[512];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

int list(store::ProfileStore& store, std::int64_t lineage, std::ostream& out) {
  out << format("%4s  %-12s %-14s %-16s %6s %8s %10s  %s\n", "id", "rig", "law", "config_hash", "width", "samples",
                "iterations", "created");
  for (const auto& l : store.lineages())
    out << format("%4lld  %-12s %-14s %-16s %6u %8llu %10u  %s\n", static_cast<long long>(l.id), l.key.rig.c_str(),
                  l.key.law.c_str(), l.key.config_hash.c_str(), l.width, static_cast<unsigned long long>(l.samples),
                  l.iterations, l.created_at.c_str());
  if (lineage > 0) {
    for (const auto& it : store.iterations(lineage))
      out << format("  iteration %4u  %10llu bytes  checksum %016llx  %s\n", it.iteration,
                    static_cast<unsigned long long>(it.bytes), static_cast<unsigned long long>(it.checksum),
                    it.committed_at.c_str());
  }
  for (const auto& q : store.quarantined(lineage))
    out << format("  quarantined: lineage %lld iteration %u at %s: ", static_cast<long long>(q.lineage_id), q.iteration,
                  q.quarantined_at.c_str())
        << q.reason << "\n";
  return 0;
}

// Every iteration against its checksum; exit 1 when one is damaged (the next pam-memory run
// quarantines it and the lineage goes on from the one before).
int verify(store::ProfileStore& store, std::ostream& out) {
  std::size_t n = 0;
  for (const auto& l : store.lineages()) n += l.iterations;
  const auto damaged = store.verify();
  for (const auto& d : damaged) out << "DAMAGED " << d.reason << "\n";
  out << n << " iterations checked, " << damaged.size() << " damaged\n";
  return damaged.empty() ? 0 : 1;
}

int export_csv(store::ProfileStore& store, const StoreToolArgs& a, std::ostream& out, std::ostream& err) {
  std::uint32_t k = a.iteration;
  if (k == 0) {
    const auto its = store.iterations(a.lineage);
    if (its.empty()) {
      err << "pam-memory export: lineage " << a.lineage << " has no committed iteration\n";
      return 1;
    }
    k = its.back().iteration;
  }
  const std::string path =
      a.out.empty() ? "lineage_" + std::to_string(a.lineage) + "_iteration_" + std::to_string(k) + ".csv" : a.out;
  // Columns named by the law's profile layout (w0.., theta0.., rho, varrho; u_ff), p0.. otherwise.
  std::vector<std::string> columns;
  if (const auto l = store.lineage_by_id(a.lineage))
    if (const auto layout = math::layout_for(l->key.law, static_cast<int>(l->width))) columns = layout->columns;
  store.export_csv(a.lineage, k, path, columns);
  out << "wrote " << path << (columns.empty() ? " (columns p0..: not a layout of this project's laws)" : "") << "\n";
  return 0;
}

}  // namespace

int run_store_tool(const StoreToolArgs& a, std::ostream& out, std::ostream& err) {
  store::ProfileStore store(a.database, store::ProfileStore::Open::MustExist);
  if (a.command == "list") return list(store, a.lineage, out);
  if (a.command == "verify") return verify(store, out);
  if (a.lineage <= 0) {
    err << "pam-memory " << a.command << ": --lineage ID is required (see pam-memory list)\n";
    return 2;
  }
  if (a.command == "delete") {
    if (!store.delete_lineage(a.lineage)) {
      err << "pam-memory delete: no lineage " << a.lineage << "\n";
      return 1;
    }
    out << "deleted lineage " << a.lineage << "\n";
    return 0;
  }
  if (a.command == "export") return export_csv(store, a, out, err);
  if (a.command == "restore") {
    if (a.iteration == 0) {
      err << "pam-memory restore: --iteration K is required (pam-memory list --lineage " << a.lineage
          << " shows the quarantined ones)\n";
      return 2;
    }
    try {
      const std::uint64_t sum = store.restore(a.lineage, a.iteration);
      out << format("restored iteration %u of lineage %lld (checksum %016llx): the lineage goes on from it\n",
                    a.iteration, static_cast<long long>(a.lineage), static_cast<unsigned long long>(sum));
      return 0;
    } catch (const store::StoreError& e) {
      err << "pam-memory restore: " << e.what() << "\n";
      return 1;
    }
  }
  err << "pam-memory: unknown command '" << a.command << "'; accepted: list, export, delete, verify, restore\n";
  return 2;
}

}  // namespace pam::services
