# Module coupling: every .cpp in this folder belongs to liblbfe.
file(GLOB LBFE_coupling_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(lbfe PRIVATE ${LBFE_coupling_SOURCES})
# The watertight crossing test relies on E(p,q) = -E(q,p) exactly in floating point, which a fused
# multiply-add would break (surface_lattice.cpp, CrossLine).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/surface_lattice.cpp TARGET_DIRECTORY lbfe PROPERTIES
                            COMPILE_OPTIONS
                            -ffp-contract=off)
