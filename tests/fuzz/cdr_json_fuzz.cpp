// The JSON printer of `pamctl echo` (services/topic/cdr_json.hpp), which walks a sample's CDR bytes
// as its idl/ description says: the first byte picks one of the topic table's types, the rest is
// the sample (copied to a buffer of exactly its size, so ASan sees a read past it). Properties: the
// printer returns one JSON object ('{' ... '}') or refuses with std::invalid_argument, nothing
// else; it never allocates what the bytes cannot hold (a string or sequence length is checked
// against the bytes left before anything is made of it). Seeds (tests/fuzz/corpus/cdr_json): a
// PlantState and a Health as Fast DDS serialises them.
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz/fuzz_support.hpp"
#include "services/topic/cdr_json.hpp"

namespace {

const std::vector<pam::services::topic::CdrJson>& printers() {
  static const std::vector<pam::services::topic::CdrJson> p = [] {
    std::vector<pam::services::topic::CdrJson> v;
    for (const char* t :
         {"pam::msg::PlantState", "pam::msg::Health", "pam::msg::ValveCommand", "pam::msg::TrialCommand",
          "pam::msg::TrialStatus", "pam::msg::OperatorCommand", "pam::msg::ControllerTelemetry",
          "pam::msg::TelemetrySample", "pam::msg::IterationSummary", "pam::msg::StoreStatus", "pam::msg::MemoryRequest",
          "pam::msg::MemoryReply", "pam::msg::ProfileChunk"})
      v.push_back(pam::services::topic::json_printer(t));
    return v;
  }();
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const auto& p = printers()[data[0] % printers().size()];
  const std::size_t n = size - 1;
  std::unique_ptr<std::uint8_t[]> sample(new std::uint8_t[n > 0 ? n : 1]);
  if (n > 0) std::memcpy(sample.get(), data + 1, n);
  try {
    const std::string j = p(sample.get(), n);
    PAM_FUZZ_CHECK(j.size() >= 2 && j.front() == '{' && j.back() == '}');
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
