# pam-foxglove (a Foxglove WebSocket server): the protocol in pam_foxglove_core (DDS-free, tested),
# the WebSocket server on websocketpp + standalone Asio (Debian's libwebsocketpp-dev, libasio-dev;
# no DDS, tested with a client), the DDS shell in foxglove_app.cpp.
find_package(nlohmann_json REQUIRED GLOBAL)  # (GLOBAL: the tests link it too)
find_path(WEBSOCKETPP_INCLUDE websocketpp/server.hpp REQUIRED)
find_path(ASIO_INCLUDE asio.hpp REQUIRED)
add_library(pam_foxglove_core foxglove_protocol.cpp foxglove_server.cpp)
target_include_directories(pam_foxglove_core PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${WEBSOCKETPP_INCLUDE} ${ASIO_INCLUDE})
target_compile_definitions(pam_foxglove_core PRIVATE ASIO_STANDALONE)
target_link_libraries(pam_foxglove_core PUBLIC pam_topic_tool PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog pam_warnings)
add_executable(pam-foxglove foxglove_app.cpp)
target_link_libraries(pam-foxglove PRIVATE pam_foxglove_core pam_service pam_realtime pam_version pam_warnings)
