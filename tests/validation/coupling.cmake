# LB–FE coupling (src/coupling): coupled scenes against the lattice's own static sphere, published
# drag and Stokes settling, and the failure of a surface that moves too fast. Small cells (sphere
# diameter 12 lu, l_fea = 2) keep each case under a minute on 2 cores.
set(CPL_SPHERE -diameter_lu 12 -solid_fraction 0.125)

# Rigid limit: clamped FE sphere vs the sphere-array scene at the same resolution (measured 0.9 %),
# and vs Zick & Homsy (1.6 %); force balance link drag = G N_fluid at steady state.
lbfe_add_validation(coupling_fixed_sphere TIMEOUT 240 ARGS -scene fixed-sphere ${CPL_SPHERE} -compare_static
                    CHECKS drag_ratio_to_static~rel:0.02 drag_coefficient~rel:0.05 force_balance=1:0.01 converged=1:0)
lbfe_add_validation(coupling_fixed_sphere_np2 NP 2 TIMEOUT 240 ARGS -scene fixed-sphere ${CPL_SPHERE}
                    CHECKS drag_coefficient~rel:0.05 force_balance=1:0.01 converged=1:0)

# Free sphere settling (rho_s/rho_f = 2, c = 0.03): terminal velocity vs Stokes with Hasimoto's
# periodic correction (measured 0.8 % at 3000 steps), Re < 0.1.
lbfe_add_validation(coupling_settling_sphere TIMEOUT 300 ARGS -scene settling-sphere -steps 2000
                    CHECKS terminal_velocity~rel:0.05 reynolds<0.1)

# Galilean check: sphere moving at 0.02 lu/step through fluid started at that speed vs held still
# (measured 1.5 %).
lbfe_add_validation(coupling_moving_sphere TIMEOUT 240 ARGS -scene moving-sphere ${CPL_SPHERE}
                    CHECKS drag_ratio_to_fixed~rel:0.02)

# A surface moving more than half a lattice spacing per step is stopped with a clear error.
lbfe_add_validation(coupling_too_fast TIMEOUT 60 ARGS -scene moving-sphere ${CPL_SPHERE} -velocity 0.6,0,0
                    CHECKS "fail:lattice spacings in one step")

# Clamped deformable fibre (d = 8, L = 24 lu) in a channel cross flow: the coupled steady tip
# deflection equals the static FE fibre loaded by the time-averaged coupling forces (measured 1e-7).
# The 1:1 run also pins its tip deflection and drag (0.1341135, 0.2646180), the values the runs with
# several LB steps per FE step below are held to.
lbfe_add_validation(coupling_fibre_in_flow TIMEOUT 300 ARGS -scene fibre-in-flow -steps 2000
                    CHECKS tip_deflection~rel:0.01 drag>0 tip_deflection=0.1341135:1.3e-6 drag=0.2646180:2.6e-6)
# The same with every cut link's crossing computed exactly every step (-coupling_link_tolerance 0):
# the default tolerance (1e-3) moved the tip deflection by 3.0e-7 and the drag by 2.2e-9 relative.
lbfe_add_validation(coupling_fibre_in_flow_exact_links TIMEOUT 300
                    ARGS -scene fibre-in-flow -steps 2000 -coupling_link_tolerance 0
                    CHECKS tip_deflection~rel:0.01 tip_deflection=0.1341135:1.3e-6 drag=0.2646180:2.6e-6)
# On 2 ranks (the lattice split across the fibre, the scene's default) the same steady state.
lbfe_add_validation(coupling_fibre_in_flow_np2 NP 2 TIMEOUT 300 ARGS -scene fibre-in-flow -steps 2000
                    CHECKS tip_deflection=0.1341135:1.3e-6 drag=0.2646180:2.6e-6 tip_deflection~rel:0.01)

# Several LB steps per FE step (the FE step k times longer, link forces averaged over its k LB
# steps) give the 1:1 steady state: tip deflection and drag within 1e-5 of the 1:1 run (measured
# 1.2e-7 at k = 2, 3.6e-7 at k = 4), and the coupled fibre still matches its static reference.
foreach(k 2 4)
  lbfe_add_validation(coupling_fibre_in_flow_lb${k}_per_fe TIMEOUT 120
                      ARGS -scene fibre-in-flow -steps 2000 -coupling_lb_steps_per_fe ${k}
                      CHECKS tip_deflection=0.1341135:1.3e-6 drag=0.2646180:2.6e-6 tip_deflection~rel:0.01)
endforeach()
