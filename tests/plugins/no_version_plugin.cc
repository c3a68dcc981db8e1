// A shared library that is not a uniat plugin: neither exported function.
extern "C" __attribute__((visibility("default"))) int not_a_uniat_plugin() { return 42; }
