ohby_module(capture DEPS ohby_core ohby_posix ohby_rec ohby_math ohby_geo fmt::fmt nlohmann_json::nlohmann_json)
