# Module fem: every .cpp in this folder belongs to liblbfe.
file(GLOB LBFE_fem_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
target_sources(lbfe PRIVATE ${LBFE_fem_SOURCES})
# The explicit step's fused product and update round like PETSc's MatMult and the separate pass
# (fem/upper_block_product.h) only without FMA contraction, which -march=native (LBFE_NATIVE) enables.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/newmark.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
