efish_test(validation_bem SOURCES test_bem_convergence.cpp DEPS efish::validation LABELS convergence)
