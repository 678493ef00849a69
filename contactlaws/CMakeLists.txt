# Contact laws: one module (shared library) per law, loaded by name at run time.
wetdem_add_module(law linear SOURCES linear/linear.cpp)
wetdem_add_module(law viscous SOURCES viscous/viscous.cpp)
wetdem_add_module(law hertz SOURCES hertz/hertz.cpp)
wetdem_add_module(law mindlin SOURCES mindlin/mindlin.cpp)
wetdem_add_module(law capillary_maugis SOURCES capillary_maugis/capillary_maugis.cpp)
wetdem_add_module(law rolling_pivoting SOURCES rolling_pivoting/rolling_pivoting.cpp)
