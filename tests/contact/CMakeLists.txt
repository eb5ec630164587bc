efish_test(contact SOURCES test_contact.cpp DEPS efish::contact efish::model LABELS unit)
