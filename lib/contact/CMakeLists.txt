# Solid walls and objects: penalty contact between the robot's outline and the scene's shapes.
efish_module(contact
  SOURCES src/contact.cpp
  DEPS efish::model efish::dynamics)
