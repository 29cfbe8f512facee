# Ipopt 3.11 (Debian coinor-libipopt-dev, MUMPS): nlp_solver "ipopt" and qp_solver "ipopt".
romopt_add_plugin(NAME ipopt KIND nlp_solver
  SOURCES ipopt_plugin.cpp ipopt_options.cpp ipopt_nlp_solver.cpp ipopt_qp_solver.cpp
  LIBS PkgConfig::IPOPT)
