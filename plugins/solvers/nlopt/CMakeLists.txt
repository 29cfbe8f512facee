# NLopt (Debian libnlopt-dev): SLSQP, AUGLAG (+LBFGS), MMA, CCSAQ; multipliers recovered by core's
# KKT least squares (romopt/optim/kkt_multipliers.h).
romopt_add_plugin(NAME nlopt KIND nlp_solver SOURCES nlopt_plugin.cpp LIBS PkgConfig::NLOPT)
