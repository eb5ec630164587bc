efish_test(model SOURCES test_scene.cpp test_robot_geometry.cpp DEPS efish::model LABELS unit)
