// A shared library that is not a wetdem module (no entry point): the loader
// must refuse it with a clear message.
extern "C" int not_a_wetdem_module() { return 42; }
