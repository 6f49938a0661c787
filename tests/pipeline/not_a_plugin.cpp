extern "C" int not_a_vo_plugin_symbol(void) { return 42; }
