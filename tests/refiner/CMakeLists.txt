vo_add_test_dir()
