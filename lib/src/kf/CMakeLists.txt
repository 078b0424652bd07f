ohby_module(kf DEPS ohby_core ohby_math ohby_geo ohby_ins ohby_sim Eigen3::Eigen)
