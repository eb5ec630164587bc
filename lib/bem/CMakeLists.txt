efish_module(bem DEPS efish::core)
