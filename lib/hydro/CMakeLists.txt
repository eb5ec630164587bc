efish_module(hydro DEPS efish::dynamics)
