# modelopt: the outer level of the bilevel model optimization (Algorithm 1): the
# Envelope-Theorem gradient of the optimal inner cost and the outer step rules.
target_sources(romopt_core PRIVATE envelope_gradient.cpp step_rule.cpp)
