add_library(pam_monitor_core monitor_core.cpp)
target_include_directories(pam_monitor_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_monitor_core PUBLIC pam_io pam_config pam_domain PRIVATE pam_warnings)

# The live page apart from DDS and HTTP: decimation, the per-iteration rows, the service state, JSON.
add_library(pam_live_feed json_writer.cpp live_feed.cpp)
target_include_directories(pam_live_feed PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_live_feed PUBLIC pam_monitor_core pam_domain pam_util PRIVATE pam_warnings)

# The page's own files, compiled in (web/embed.cmake); Chart.js comes from Debian's libjs-chart.js.
set(PAM_WEB_FILES index.html live.js live.css)
string(REPLACE ";" "," web_list "${PAM_WEB_FILES}")
set(web_sources "")
foreach(f IN LISTS PAM_WEB_FILES)
  list(APPEND web_sources ${CMAKE_CURRENT_SOURCE_DIR}/web/${f})
endforeach()
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/web
          -DFILES=${web_list} -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
  DEPENDS ${web_sources} ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
  COMMENT "Embedding the live page (services/monitor/web)"
  VERBATIM)

find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)  # Debian libcpp-httplib-dev
find_file(PAM_CHARTJS_FILE NAMES chart.umd.js chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH
          DOC "Chart.js (UMD build) the live page loads; Debian libjs-chart.js")
if(NOT PAM_CHARTJS_FILE)
  message(WARNING "Chart.js not found in /usr/share/javascript/chart.js (apt install libjs-chart.js); "
                  "pam-monitor --chartjs FILE can name it at run time")
  set(PAM_CHARTJS_FILE /usr/share/javascript/chart.js/chart.min.js)
endif()

add_library(pam_live_server live_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
target_include_directories(pam_live_server PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_live_server PUBLIC pam_live_feed PRIVATE pam_util PkgConfig::HTTPLIB spdlog::spdlog pam_warnings)
target_compile_definitions(pam_live_server PUBLIC PAM_CHARTJS_FILE="${PAM_CHARTJS_FILE}")

# pam-monitor's loop apart from DDS: the messages of its topics in, the table, the page and the logs out.
add_library(pam_monitor_service monitor_service.cpp)
target_include_directories(pam_monitor_service PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(pam_monitor_service PUBLIC pam_live_feed pam_wire spdlog::spdlog PRIVATE pam_warnings)

add_executable(pam-monitor monitor_app.cpp)
target_link_libraries(pam-monitor PRIVATE pam_monitor_service pam_live_server pam_service pam_realtime pam_warnings)
