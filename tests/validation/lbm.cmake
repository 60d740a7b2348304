# LBM validation (scenes against analytical or published values); see tests/CMakeLists.txt.

# Plane Poiseuille: BGK with half-way walls is second order (n = 8, 16, 32); TRT with the magic
# parameter 3/16 puts the wall exactly mid-link, so the parabola is reproduced to round-off.
lbfe_add_validation(lbm.poiseuille_bgk_order TIMEOUT 120
  ARGS -scene poiseuille -n 8 -refinements 3 -lbm_collision bgk -lbm_tau 1
  CHECKS observed_order=2:0.1 converged_n32=1:0)
lbfe_add_validation(lbm.poiseuille_trt_exact NP 2 TIMEOUT 120
  ARGS -scene poiseuille -n 16 -lbm_collision trt -lbm_tau 1 -lbm_trt_magic 0.1875
  CHECKS l2_error<1e-8 converged_n16=1:0)

# Instability: tau = 0.5001 with a strong drive stops with the named error, and the field files
# written before it hold no NaN.
lbfe_add_validation(lbm.unstable_stops_clearly TIMEOUT 60
  ARGS -scene poiseuille -n 16 -lbm_collision bgk -lbm_tau 0.5001 -lbm_force 1e-3 -output_interval 50
  CHECKS "fail:LBM unstable at step")

# Simple cubic spheres, c = 0.125, d = 24: TRT with interpolated links within 2 % of Zick & Homsy;
# BGK with half-way links at tau = 0.8, 1, 1.5 (d = 16, cheaper) shows the viscosity-dependent drag
# (Rao & Schaefer): K grows as tau falls.
# A process grid (-lbm_processors_x/y/z) that does not fit the ranks is refused with the option to fix.
lbfe_add_validation(lbm.processor_grid_mismatch NP 2 TIMEOUT 60 ARGS -scene bench-lbm -n 16 -lbm_processors_x 3
                    CHECKS "fail:does not fit 2 MPI ranks")

lbfe_add_validation(lbm.sphere_array_trt TIMEOUT 300
  ARGS -scene sphere-array -solid_fraction 0.125 -diameter_lu 24 -lbm_collision trt -lbm_tau 1.5
       -lbm_boundary interpolated
  CHECKS drag_coefficient~rel:0.02 force_balance=1:1e-3 converged=1:0)
foreach(tau 0.8 1 1.5)
  lbfe_add_validation(lbm.sphere_array_bgk_tau${tau} TIMEOUT 300
    ARGS -scene sphere-array -solid_fraction 0.125 -diameter_lu 16 -lbm_collision bgk -lbm_tau ${tau}
         -lbm_steady_tol 1e-5
    CHECKS drag_coefficient~rel:0.15 converged=1:0)
endforeach()

# Square cylinder arrays (slab one node thick), c = 0.1 and 0.4, against Sangani & Acrivos.
lbfe_add_validation(lbm.cylinder_array_c0.1 TIMEOUT 300
  ARGS -scene cylinder-array -solid_fraction 0.1 -diameter_lu 40 -lbm_collision trt -lbm_tau 1.5
       -lbm_boundary interpolated
  CHECKS drag_per_length~rel:0.02 permeability~rel:0.02 converged=1:0)
lbfe_add_validation(lbm.cylinder_array_c0.4 TIMEOUT 300
  ARGS -scene cylinder-array -solid_fraction 0.4 -diameter_lu 40 -lbm_collision trt -lbm_tau 1.5
       -lbm_boundary interpolated
  CHECKS drag_per_length~rel:0.02 permeability~rel:0.02 converged=1:0)

# Orthogonal fibre stacks: the lattice porosity tends to 1 - pi d/(4 s) as d grows.
foreach(arr inline staggered)
  lbfe_add_validation(lbm.fibre_porosity_${arr}_d8 TIMEOUT 60
    ARGS -scene fibre-cell -arrangement ${arr} -porosity 0.6 -diameter_lu 8 -flow none
    CHECKS porosity_lattice~rel:0.03)
  lbfe_add_validation(lbm.fibre_porosity_${arr}_d32 TIMEOUT 60
    ARGS -scene fibre-cell -arrangement ${arr} -porosity 0.6 -diameter_lu 32 -flow none
    CHECKS porosity_lattice~rel:0.005)
endforeach()

# Fibre cell flow, both drives: steady, and the body-force drive balances the drag.
lbfe_add_validation(lbm.fibre_cell_through_body NP 2 TIMEOUT 120
  ARGS -scene fibre-cell -arrangement staggered -porosity 0.6 -diameter_lu 8 -flow through -drive body
       -lbm_collision trt -lbm_boundary interpolated -fibre_diameter_m 1e-5
  CHECKS converged=1:0 force_balance=1:1e-3 permeability>0.01 permeability<0.05)
lbfe_add_validation(lbm.fibre_cell_inplane_pressure TIMEOUT 120
  ARGS -scene fibre-cell -arrangement inline -porosity 0.6 -diameter_lu 8 -flow inplane -drive pressure
       -lbm_collision trt -lbm_boundary interpolated
  CHECKS converged=1:0 permeability>0.01 permeability<0.05)
