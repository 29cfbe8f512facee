# modelopt: the outer level of the bilevel model optimization (Algorithm 1): the
# Envelope-Theorem gradient of the optimal inner cost and the outer step rules.
target_sources(romopt_core PRIVATE envelope_gradient.cpp step_rule.cpp)
# Gradient checks (`romopt check-gradient`): finite differences of re-solved costs and the
# implicit-function-theorem sensitivity (SuiteSparseQR; include path and libraries from optim/).
target_sources(romopt_core PRIVATE ift_sensitivity.cpp gradient_check.cpp)
