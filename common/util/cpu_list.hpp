// CPU lists as in the experiment's plant.realtime_cpus and in taskset/systemd's CPUAffinity=:
// "" (none), "last" (the highest-numbered online CPU), or numbers and ranges such as "1", "2,3",
// "0-3,6". Pure: the online CPU count comes from the caller.
#pragma once

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string>
#include <vector>

namespace pam::util {

// The CPUs of `text`, sorted, each once. Throws std::invalid_argument saying what is wrong. A CPU
// number at or above `online` is kept (the caller decides: the config check passes a large online
// count; the service warns that it is not there).
inline std::vector<int> parse_cpu_list(const std::string& text, int online) {
  std::vector<int> cpus;
  if (text.empty()) return cpus;
  if (text == "last") {
    if (online < 1) throw std::invalid_argument("'last': no CPU is online");
    return {online - 1};
  }
  std::size_t i = 0;
  auto number = [&]() {
    if (i >= text.size() || !std::isdigit(static_cast<unsigned char>(text[i])))
      throw std::invalid_argument("'" + text + "': expected a CPU number at position " + std::to_string(i + 1) +
                                  " (a list such as 1 or 2,3 or 0-3, or 'last')");
    long v = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      v = v * 10 + (text[i++] - '0');
      if (v > 4095) throw std::invalid_argument("'" + text + "': CPU numbers go up to 4095");
    }
    return static_cast<int>(v);
  };
  while (true) {
    const int a = number();
    int b = a;
    if (i < text.size() && text[i] == '-') {
      ++i;
      b = number();
      if (b < a)
        throw std::invalid_argument("'" + text + "': the range " + std::to_string(a) + "-" + std::to_string(b) +
                                    " is backwards");
    }
    for (int c = a; c <= b; ++c) cpus.push_back(c);
    if (i == text.size()) break;
    if (text[i] != ',')
      throw std::invalid_argument("'" + text + "': unexpected '" + std::string(1, text[i]) +
                                  "' (CPUs are separated by ',')");
    ++i;
  }
  std::sort(cpus.begin(), cpus.end());
  cpus.erase(std::unique(cpus.begin(), cpus.end()), cpus.end());
  return cpus;
}

}  // namespace pam::util
