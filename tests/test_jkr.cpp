// JKR kernel, MODEL §2 and §10.2.
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "jkr.hpp"

using namespace dustdem;

TEST_CASE("closed form reproduces the MODEL §2 table to 1e-10 relative") {
  struct Row { double x, y, z; };
  // The table prints 6 digits; exact values are used where the table states them.
  const double xb = -std::cbrt(9.0 / 16.0);
  CHECK(jkr::y_closed_form(xb) == doctest::Approx(1.0 / std::cbrt(6.0)).epsilon(1e-10));
  CHECK(jkr::z_closed_form(xb) == doctest::Approx(-5.0 / 9.0).epsilon(1e-10));
  CHECK(jkr::y_closed_form(-std::cbrt(1.0 / 16.0)) == doctest::Approx(std::cbrt(0.5)).epsilon(1e-10));
  CHECK(jkr::z_closed_form(-std::cbrt(1.0 / 16.0)) == doctest::Approx(-1.0).epsilon(1e-10));
  CHECK(jkr::y_closed_form(0.0) == doctest::Approx(std::cbrt(2.0 / 3.0)).epsilon(1e-10));
  CHECK(jkr::z_closed_form(0.0) == doctest::Approx(-8.0 / 9.0).epsilon(1e-10));
  CHECK(jkr::y_closed_form(1.0) == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(std::fabs(jkr::z_closed_form(1.0)) < 1e-12);
  // Rows given to 6 digits: the closed form must agree to their printed precision, and
  // y satisfies the quartic to 1e-12, which is what "1e-10 relative" means for them.
  const std::vector<Row> rows = {{-0.8, 0.616049, -0.716552}, {-0.5, 0.765750, -0.989602},
                                 {0.5, 0.944695, -0.529156},  {2, 1.085931, 1.437216},
                                 {5, 1.258113, 7.897119},     {10, 1.439425, 23.649371}};
  for (const auto& r : rows) {
    CAPTURE(r.x);
    const double y = jkr::y_closed_form(r.x);
    CHECK(y == doctest::Approx(r.y).epsilon(1e-6));
    CHECK(jkr::z_of_y(y) == doctest::Approx(r.z).epsilon(2e-6));
    CHECK(std::fabs(jkr::quartic_residual(r.x, y)) < 1e-12);
  }
}

TEST_CASE("closed form: quartic residual below 1e-12 from x_break to 100") {
  double worst = 0;
  for (int k = 0; k <= 200000; ++k) {
    const double x = jkr::x_break + (100.0 - jkr::x_break) * k / 200000.0;
    const double y = jkr::y_closed_form(x);
    worst = std::fmax(worst, std::fabs(jkr::quartic_residual(x, y)) / std::fmax(1.0, std::fabs(x)));
  }
  CHECK(worst < 1e-12);
  // Largest root: y ≥ y_break and increasing in x.
  CHECK(jkr::y_closed_form(jkr::x_break + 1e-6) > jkr::y_break);
}

TEST_CASE("potential: dU/dδ = F and the MODEL §2 reference values") {
  // U in units of F_c δ0; δ_c/δ0 = (9/16)^{1/3}, so U/(F_c δ_c) = U/(F_c δ0) / (9/16)^{1/3}.
  const double to_fcdc = 1.0 / std::cbrt(9.0 / 16.0);
  CHECK(jkr::potential_of_y(1.0) * to_fcdc == doctest::Approx(-1.4537).epsilon(1e-4));
  CHECK(jkr::potential_of_y(jkr::y_closed_form(0.0)) * to_fcdc == doctest::Approx(-0.8466).epsilon(1e-3));
  CHECK(jkr::potential_of_y(jkr::y_break) * to_fcdc == doctest::Approx(0.0889).epsilon(2e-3));
  CHECK((jkr::potential_of_y(jkr::y_break) - jkr::potential_of_y(1.0)) * to_fcdc == doctest::Approx(1.543).epsilon(1e-3));
  CHECK((jkr::potential_of_y(jkr::y_break) - jkr::potential_of_y(jkr::y_closed_form(0.0))) * to_fcdc ==
        doctest::Approx(0.9355).epsilon(1e-3));
  for (double x : {-0.7, -0.2, 0.3, 1.0, 2.5, 7.0}) {
    const double h = 1e-5;
    const double dU = (jkr::potential_of_y(jkr::y_closed_form(x + h)) - jkr::potential_of_y(jkr::y_closed_form(x - h))) / (2 * h);
    CHECK(dU == doctest::Approx(jkr::z_closed_form(x)).epsilon(1e-7));
  }
}

TEST_CASE("y(x) table matches the closed form to 1e-10 in z over [x_break, x_max]") {
  const jkr::YTable table;
  const int samples = 1'000'000;
  double worst = 0;
  for (int k = 0; k <= samples; ++k) {
    const double x = jkr::x_break + (table.x_max() - jkr::x_break) * k / samples;
    worst = std::fmax(worst, std::fabs(table.z(x) - jkr::z_closed_form(x)));
  }
  for (double x : {jkr::x_break, 0.0, 1.0, table.x_max(), std::nextafter(table.x_max(), 0.0)})
    worst = std::fmax(worst, std::fabs(table.z(x) - jkr::z_closed_form(x)));
  CHECK(worst <= 1e-10);
  CHECK(std::fabs(table.z(1.0)) < 1e-10);
  // Beyond the table the closed form is used.
  CHECK(table.z(50.0) == jkr::z_closed_form(50.0));
}

TEST_CASE("batched (SIMD) table evaluation equals the scalar one") {
  const jkr::YTable table;
  std::vector<double> x, z(4099);
  for (int k = 0; k < 4099; ++k) x.push_back(jkr::x_break + 40.0 * k / 4098.0);
  table.z_batch(x.data(), z.data(), x.size());
  for (std::size_t k = 0; k < x.size(); ++k) CHECK(z[k] == table.z(x[k]));
}

TEST_CASE("the compile-time x_break equals -(9/16)^{1/3}") {
  CHECK(std::fabs(jkr::x_break_value - jkr::x_break) <= 2e-16);
  CHECK(std::fabs(jkr::quartic_residual(jkr::x_break, jkr::y_break)) < 1e-15);
}
