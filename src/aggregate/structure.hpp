#pragma once
// Structure figures and checks of an aggregate (MODEL §9).
#include <string>

#include "aggregate/aggregate.hpp"

namespace dustdem {

struct StructureReport {
  std::int64_t n = 0, bonds = 0;
  double radius_of_gyration = 0;    // [m]
  double characteristic_radius = 0; // sqrt(5/3) R_g [m]
  Vec3 extent;                      // max − min centre coordinate per axis [m]
  double fractal_dimension = 0;     // fit of ln N = D_f ln(R_g/r1) + ln k0 over the history
  double fractal_prefactor = 0;     // k0
};

double radius_of_gyration(const std::vector<Vec3>& positions);
StructureReport structure_report(const Aggregate& agg);
// Centre of the axis-aligned bounding box of the centres (the compression box is centred there).
Vec3 bounding_box_centre(const std::vector<Vec3>& positions);
// MODEL §6.5: L0 = max over the axes of (extent + 2 r1).
double initial_box_length(const std::vector<Vec3>& positions, double radius);

struct ContactCheck {
  double min_distance = 0;        // smallest centre distance [m]
  std::int64_t touching_pairs = 0;// pairs with |d − 2r1| < 1e-9 r1
  bool bonds_touch = false;       // every bond at |d − 2r1| < 1e-9 r1
  bool bonds_form_tree = false;   // N − 1 bonds connecting all particles
  bool touching_equals_bonds = false;
};
// Cell-grid search over all pairs closer than 2r1(1 + 1e-6).
ContactCheck check_contacts(const Aggregate& agg);

}  // namespace dustdem
