ohby_module(link DEPS ohby_core ohby_posix Threads::Threads)
