# The committed .clang-format, applied to every C/C++ file (tests/style/format.sh).
add_test(NAME Style.format COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format.sh)
set_tests_properties(Style.format PROPERTIES LABELS unit TIMEOUT 60)
# No hub: at most 400 lines per file under common/ and services/, 200 per service app (tests/style/sizes.sh).
add_test(NAME Style.sizes COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sizes.sh)
set_tests_properties(Style.sizes PROPERTIES LABELS unit TIMEOUT 60)
# Every configuration key in a field named as its last part (tests/style/key_fields.py).
add_test(NAME Style.key_fields COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/key_fields.py)
set_tests_properties(Style.key_fields PROPERTIES LABELS unit TIMEOUT 60)
