efish_test(model SOURCES test_scene.cpp DEPS efish::model LABELS unit)
