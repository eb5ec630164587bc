efish_module(control DEPS efish::core)
