# Contact laws: one module (shared library) per law, loaded by name at run time.
wetdem_add_module(law linear SOURCES linear/linear.cpp)
wetdem_add_module(law viscous SOURCES viscous/viscous.cpp)
