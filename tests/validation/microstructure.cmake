# The compression column's element size in units of the fibre (-elements_across, docs/microstructure.md):
# an element size the saturated run's LB-FE coupling cannot use is refused before anything runs (d = 8,
# N = 2: elements of 4 lattice spacings, above the coupling's 3), and so is an element size given twice.
# The dofs it gives (the default is N = d / 2, a self-similar mesh at 2d) are in
# tests/python/test_study_microstructure.py. Each costs about a second.
lbfe_add_validation(micro_elements_across_too_coarse TIMEOUT 60
                    ARGS -scene compression -diameter_lu 8 -elements_across 2
                    CHECKS fail:needs triangles of)
lbfe_add_validation(micro_elements_across_too_fine TIMEOUT 60
                    ARGS -scene compression -diameter_lu 8 -elements_across 12
                    CHECKS fail:needs triangles of)
lbfe_add_validation(micro_elements_across_with_l_fea TIMEOUT 60
                    ARGS -scene compression -fluid none -elements_across 4 -coupling_l_fea 2
                    CHECKS fail:give only one)
