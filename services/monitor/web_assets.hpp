// The live page's own files (services/monitor/web/), compiled into pam-monitor by web/embed.cmake,
// so the binary serves them wherever it is installed. Chart.js is not among them: it is read from
// Debian's libjs-chart.js at start-up (LiveServer).
#pragma once

#include <string_view>
#include <vector>

namespace pam::services {

struct WebAsset {
  std::string_view path;          // "/index.html"
  std::string_view content_type;  // "text/html; charset=utf-8"
  std::string_view body;
};

const std::vector<WebAsset>& web_assets();

}  // namespace pam::services
