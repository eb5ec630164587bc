efish_module(dynamics DEPS efish::core)
