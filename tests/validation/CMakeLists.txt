efish_test(validation_bem SOURCES test_bem_convergence.cpp DEPS efish::validation LABELS convergence)
efish_test(validation_bem3d SOURCES test_bem3d_convergence.cpp DEPS efish::validation LABELS convergence)
efish_test(validation_bem3d_hemisphere_robot SOURCES test_bem3d_hemisphere_robot.cpp DEPS efish::validation LABELS validation)
