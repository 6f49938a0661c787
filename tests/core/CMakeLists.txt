vo_add_test(vo_core_test SOURCES config_test.cpp camera_test.cpp LIBS vo_core)
