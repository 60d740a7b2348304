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
# A dry column (-fluid none) is not refused for a stack too stiff against the fluid's bulk modulus: that
# check is the saturated run's (the staggered n = 0.85 study point at its lower stress was refused after
# computing E_static). E_static given and no preload: it meshes and stops, ~2 s each.
lbfe_add_validation(micro_dry_stiff_stack_not_refused TIMEOUT 60
                    ARGS -scene compression -fluid none -preload 0 -static_modulus 0.2
                    CHECKS estatic_over_ef=0.2:1e-9)
lbfe_add_validation(micro_wet_stiff_stack_refused TIMEOUT 60
                    ARGS -scene compression -preload 0 -static_modulus 0.2 -permeability 0.05
                    CHECKS fail:poroelastic)
