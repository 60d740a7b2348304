# Contact (src/contact): dry static sphere contact against Hertz (scene hertz). Defaults: d = 1 cm,
# E = 1 MPa, nu = 0.3, 8 elements across, the contact refined to min(d/96, a_min/3), s_c = 0.05,
# sigma = 0.01 contact sizes, A = half Hertz's peak pressure. Measured (docs/contact.md):
# sphere-plates -0.9 % at F = 0.003 N (2 delta/R = 0.38 %) and -3.75 % at 0.03 N (1.75 %), the slope
# of log F over log approach 1.529; a sphere pair (two facing hemispheres) -4.0 % at 0.03 N. The
# FE approach lies below Hertz by the finite-sphere term, which grows like a/R.
lbfe_add_validation(contact_hertz_plates TIMEOUT 180
                    ARGS -scene hertz -geometry sphere-plates -forces 0.003,0.03
                    CHECKS approach~rel:0.05 max_relative_error<0.05 hertz_exponent=1.5:0.05 min_gap>0)
lbfe_add_validation(contact_hertz_pair TIMEOUT 180
                    ARGS -scene hertz -geometry sphere-sphere -force 0.03
                    CHECKS approach~rel:0.05 min_gap>0)
lbfe_add_validation(contact_hertz_np2 NP 2 TIMEOUT 180
                    ARGS -scene hertz -geometry sphere-sphere -force 0.03
                    CHECKS approach~rel:0.05 min_gap>0)
# Bad input: a load beyond the small-strain range is refused before any meshing.
lbfe_add_validation(contact_hertz_large_load TIMEOUT 60
                    ARGS -scene hertz -force 5
                    CHECKS fail:small-strain)

# The compression column (scene compression, docs/compression.md): the dry stack, the refusals, and
# the saturated run against its own dry modulus and the no-fit prediction.
# Dry, the defaults: staggered n = 0.7, 4 layers, d = 8 lu, preload sigma_p/E_f = 2e-4, increment
# 4e-5: E_static/E_f = 0.01745 (the tangent; the secant at the total 0.0108), strain ~ stress^0.60
# (the crossings' Hertz contacts), preload strain 1.92 %. The linearity of increments and the inline
# / staggered ratio are in tests/python/test_compression.py.
lbfe_add_validation(compression_dry TIMEOUT 300
                    ARGS -scene compression -fluid none
                    CHECKS estatic_over_ef=0.01745:0.0005 static_exponent=0.6:0.05 preload_strain<0.025
                           porosity~rel:0.01)
lbfe_add_validation(compression_bad_porosity TIMEOUT 60
                    ARGS -scene compression -porosity 0.3 -diameter_lu 5
                    CHECKS fail:cannot)
lbfe_add_validation(compression_too_compressible TIMEOUT 60
                    ARGS -scene compression -static_modulus 0.5 -compressibility 0.3 -preload 0
                    CHECKS fail:incompressible)
# Refused only after the dry relaxation under the load (60-110 s beside other tests in CI): the
# limit leaves room for a loaded -j2 run.
lbfe_add_validation(compression_beyond_small_strain TIMEOUT 300
                    ARGS -scene compression -fluid none -preload 0 -load 0.0015
                    CHECKS fail:small-strain)
lbfe_add_validation(compression_explicit_contact_too_stiff TIMEOUT 120
                    ARGS -scene compression -static_modulus 0.0104 -permeability 0.053 -contact_implicit false
                         -density_ratio 1 -preload 0 -load 2e-4
                    CHECKS fail:too stiff)
# Saturated, the demo's run (runs/demo.opts: 6 layers, interpolated walls, rho_s/rho_f = 10, the
# increment ramped over 0.3 H^2/c_v, to 1.0 H^2/c_v, the walls' fluid mass put back): measured
# E_b/E_f = 0.01555 (fit, K from the permeability run) against E_static/E_f = 0.01556 (-0.08 %),
# prediction rms 1.50 % (no fitting: K and E_static), fit rms 1.50 %; ~20 s on one core. The scene's
# defaults (4 layers, half-way walls) give +3.6 %, 3.77 % and 3.42 % (docs/compression.md): the
# discrete column's lag behind the continuum theory is what the fit's 2 % fails on at 4 layers.
lbfe_add_validation(compression_saturated TIMEOUT 900
                    ARGS -options_file runs/demo.opts
                    CHECKS eb_over_ef~rel:0.05 prediction_rms_error<0.05 fit_rms_error<0.02)

# A rigid top plate carrying the load increment (-plate, docs/compression.md): 2 layers, no preload,
# K and E_static given (no pre-runs), to 1.0 H^2/c_v (1269 steps). Permeable (a contact partner
# only, the fluid drains through it into the free fluid): the fibres carry the plate's load
# (measured 1.052 of it over the last quarter of the run), the top layer settles 0.091 lu.
# Impermeable (the lattice's top wall, moving with the plate by transpiration): the column is
# sealed, so the pore fluid carries the load (measured 1.021 of it; bottom excess pressure 1.12
# sigma0, undrained theory 0.985) and the top layer settles 0.0023 lu, 1/39 of the drained column's.
# ~10 s of CPU each (25-60 s wall beside other jobs).
lbfe_add_validation(compression_plate_permeable TIMEOUT 300
                    ARGS -scene compression -layers 2 -preload 0 -static_modulus 0.01 -permeability 0.053
                         -plate permeable
                    CHECKS plate_contact_fraction=1:0.15 plate_fluid_fraction=0:1e-12 top_settlement>0.05)
lbfe_add_validation(compression_plate_impermeable TIMEOUT 300
                    ARGS -scene compression -layers 2 -preload 0 -static_modulus 0.01 -permeability 0.053
                         -plate impermeable
                    CHECKS plate_fluid_fraction=1:0.1 plate_contact_fraction<0.1
                           bottom_excess_pressure_over_load>0.8 top_settlement<0.01)
lbfe_add_validation(compression_plate_needs_fluid TIMEOUT 120
                    ARGS -scene compression -fluid none -plate impermeable
                    CHECKS "fail:-plate impermeable needs the saturated run")

# The explicit dry relaxation's stability guard: on the sparse staggered n = 0.85 stack (d = 9, long
# soft spans) its contact spring goes unstable in the second relaxation (step ~1170, a node moving
# 0.14 lu a step at dt 0.205); the run must stop with the option to change (-dry_relaxation mode),
# not diverge into the contact search (which, before the guard, grew to 24 GB and was OOM-killed).
# ~15 s.
lbfe_add_validation(compression_dry_explicit_unstable TIMEOUT 300
                    ARGS -scene compression -fluid none -arrangement staggered -porosity 0.85 -diameter_lu 9
                         -preload 5e-5 -load 1e-5 -dry_relaxation explicit
                    CHECKS "fail:went unstable")
# The same sparse stack with -dry_relaxation statics (the adaptive relaxation near rest, then the
# static contact solve; the increment straight from the preload's rest state, no explicit step):
# it completes, at the rest state of the implicit relaxation (mode, 12 min on the loaded VM):
# E_static/E_f 0.0021280413 (statics 0.0021280418), strain ~ stress^0.767 (Hertz-bending range).
# -compressibility 0.02: at 0.1 this stiff stack's modulus is refused after the dry run (0.12 of the
# fluid's bulk modulus); the dry results are dimensionless, the same to 12 digits. ~10 s (24 s on
# the loaded VM).
lbfe_add_validation(compression_dry_statics_sparse TIMEOUT 300
                    ARGS -scene compression -fluid none -arrangement staggered -porosity 0.85 -diameter_lu 9
                         -preload 5e-5 -load 1e-5 -dry_relaxation statics -compressibility 0.02
                    CHECKS estatic_over_ef=0.0021280:0.00001 static_exponent=0.767:0.01)
