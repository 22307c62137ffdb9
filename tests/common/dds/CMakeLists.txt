pam_test(pam_dds_test SOURCES dds_context_test.cpp LIBS pam_dds)
add_test(NAME DdsTraffic.GoesToLoopbackOnly
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/loopback_only.sh $<TARGET_FILE:pam_dds_test>)
set_tests_properties(DdsTraffic.GoesToLoopbackOnly PROPERTIES TIMEOUT 120)
