# rom: the Basis interface, the standard bases (monomial, trigonometric, composite, LIP dynamics)
# and the reduced-order model container with its JSON files.
target_sources(romopt_core PRIVATE basis.cpp bases.cpp rom.cpp)
