// Published Stokes-flow drag of periodic arrays (docs/references.md, Micro-structures), interpolated between the
// tabulated solid fractions, with the dilute series below the first table entry.
#pragma once

namespace lbfe::lbm {

// Simple cubic array of spheres: K(c) = F / (6π μ a U), U the superficial velocity.
// Zick & Homsy, J. Fluid Mech. 115 (1982) 13, table 2, for 0.027 <= c <= 0.5236; below, the
// dilute series of Hasimoto (1959) / Sangani & Acrivos (1982).
double SphereArrayDragZickHomsy(double c);
double SphereArrayDragDilute(double c);

// Square array of cylinders, transverse flow: F / (μ U) per unit length, U superficial.
// Sangani & Acrivos, Int. J. Multiphase Flow 8 (1982) 193, for 0.05 <= c <= 0.6; below, their
// dilute expansion F/(μU) = 4π / (−½ ln c − 0.738 + c − 0.887 c² + 2.038 c³).
double CylinderArrayDragSanganiAcrivos(double c);
double CylinderArrayDragDilute(double c);

}  // namespace lbfe::lbm
