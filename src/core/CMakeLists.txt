# Module core: every .cpp in this folder belongs to liblbfe.
file(GLOB LBFE_core_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(lbfe PRIVATE ${LBFE_core_SOURCES})
