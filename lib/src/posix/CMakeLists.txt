ohby_module(posix DEPS ohby_core)
