# Every relative link between the project's markdown files, and every markdown file a comment cites,
# resolves (tests/docs/links.py).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Docs.links COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/links.py)
set_tests_properties(Docs.links PROPERTIES LABELS unit)
set_tests_properties(Docs.links PROPERTIES TIMEOUT 60)
