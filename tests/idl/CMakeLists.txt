pam_test(pam_idl_test SOURCES idl_types_test.cpp LIBS pam_idl)
