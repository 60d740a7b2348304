# Module contact: every .cpp in this folder belongs to liblbfe.
file(GLOB LBFE_contact_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(lbfe PRIVATE ${LBFE_contact_SOURCES})
