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
