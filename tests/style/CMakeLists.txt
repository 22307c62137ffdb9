# The committed .clang-format, applied to every C/C++ file (tests/style/format.sh).
add_test(NAME Style.format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format.sh)
set_tests_properties(Style.format PROPERTIES LABELS unit TIMEOUT 60)
