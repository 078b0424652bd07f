ohby_module(plot DEPS ohby_core ohby_rec ohby_geo ohby_math ohby_mission fmt::fmt)
