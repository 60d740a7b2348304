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
# (measured 1.5 %); the drag force, averaged, agrees within 0.15 % (force_ratio_to_fixed 0.99858).
lbfe_add_validation(coupling_moving_sphere TIMEOUT 240 ARGS -scene moving-sphere ${CPL_SPHERE}
                    CHECKS drag_ratio_to_fixed~rel:0.02 force_ratio_to_fixed~rel:0.01)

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

# Interpolated moving links (-lbm_boundary interpolated: Bouzidi et al. 2001 with the moving-wall
# term) on the clamped FE sphere at d = 16 (L = 26): K within 1 % of Zick & Homsy (measured
# 4.2647 vs 4.292, -0.63 %); half-way moving links at the same resolution give 4.5071 (+5.0 %), held
# here above 1.01 K_ZH = 4.335, so the pair shows the interpolated links closer. About 55 s each on
# the shared 2-core machine (LB 26 s, clamped FE 16 s).
set(CPL_SPHERE16 -scene fixed-sphere -diameter_lu 16 -solid_fraction 0.125)
lbfe_add_validation(coupling_fixed_sphere_d16_interpolated TIMEOUT 300 ARGS ${CPL_SPHERE16} -lbm_boundary interpolated
                    CHECKS drag_coefficient~rel:0.01 force_balance=1:0.01 converged=1:0)
lbfe_add_validation(coupling_fixed_sphere_d16_halfway TIMEOUT 300 ARGS ${CPL_SPHERE16}
                    CHECKS drag_coefficient>4.335 drag_coefficient~rel:0.06 converged=1:0)

# Galilean check of the drag force (links + covered/uncovered nodes per step, averaged) with the
# full scheme: interpolated moving links, the Galilean-invariant exchange (Wen et al. 2014), the
# extrapolated refill and mass put back (-lbm_conserve_mass). Measured: force ratio 0.99859, flux
# drag ratio 0.99869 (half-way defaults: 0.99858 and 1.0148), fluid mass change 1e-13. Force noise:
# the links' per-step force fluctuates by 0.21 % RMS of its mean (half-way: 1.34 %); with the
# covered and uncovered nodes' momentum the per-step drag fluctuates by 2.5 times its mean either way
# (force_rms_fluctuation 2.52 vs 2.54: a node crossed carries rho V = 0.02 against a mean drag 0.035).
lbfe_add_validation(coupling_moving_sphere_full_scheme TIMEOUT 240
                    ARGS -scene moving-sphere ${CPL_SPHERE} -lbm_boundary interpolated
                         -coupling_momentum_exchange galilean -coupling_refill extrapolated -lbm_conserve_mass
                    CHECKS force_ratio_to_fixed~rel:0.01 drag_ratio_to_fixed~rel:0.01 fluid_mass_change=0:1e-8
                           link_force_rms_fluctuation<0.01)

# The same full scheme with the covered and uncovered nodes' momentum released over each node's
# crossing time (-coupling_impulse_release crossing, coupling/impulse_release.h: 1/V = 50 steps).
# Measured: the per-step drag fluctuates by 0.0021 of its mean (2.52 without the release: what is
# left is the links' own 0.0021), its mean is that of the same run's links + impulses paid at once
# to 2.4e-12 (force_ratio_to_fixed 0.998586 either way), and deposited - released - pending is
# 8e-15 of the impulses. With the half-way defaults the release takes 2.54 to 0.0134, the links'
# 1.34 %, so the 1 % bound needs the full scheme. 7 s on the loaded 2-core VM (2.5 s CPU).
lbfe_add_validation(coupling_moving_sphere_impulse_release TIMEOUT 240
                    ARGS -scene moving-sphere ${CPL_SPHERE} -lbm_boundary interpolated
                         -coupling_momentum_exchange galilean -coupling_refill extrapolated -lbm_conserve_mass
                         -coupling_impulse_release crossing
                    CHECKS force_rms_fluctuation<0.01 force_ratio_to_unreleased=1:0.01 force_ratio_to_fixed~rel:0.01
                           impulse_release_error<1e-12)
