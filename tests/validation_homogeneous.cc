// Validation: homogeneous uniaxial loading to a logarithmic strain of 1,
// plane strain (prm/validation/uniaxial_2d.prm, compression, Johnson-Cook)
// and 3D (prm/validation/uniaxial_3d.prm, tension, saturation hardening).
// The finite-element run must reproduce, at every step, the same model
// integrated at one point with the lateral stretch found from τ_11 = 0:
// axial Cauchy stress and lateral stretch within 1e-8 relative.
#include <pfem_cut/constitutive/constitutive_model.h>
#include <pfem_cut/core/command_line.h>

#include <deal.II/base/mpi.h>
#include <deal.II/base/parameter_handler.h>

#include <pfem_cut/core/simulator.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace pfem_cut;

namespace
{
  std::vector<std::vector<double>>
  read_csv(const std::string &file, std::vector<std::string> &header)
  {
    std::ifstream in(file);
    std::string   line;
    std::getline(in, line);
    std::stringstream hs(line);
    for (std::string h; std::getline(hs, h, ',');)
      header.push_back(h);
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line))
      {
        std::stringstream   ls(line);
        std::vector<double> row;
        for (std::string v; std::getline(ls, v, ',');)
          row.push_back(std::stod(v));
        rows.push_back(row);
      }
    return rows;
  }

  /// One material point: stretch λ_axial(t) prescribed (axis 1), lateral
  /// stretches (axis 0, and 2 in 3D) from τ_00 = 0 by Newton with a
  /// finite-difference slope; plane strain keeps λ_2 = 1.
  struct OnePoint
  {
    const ConstitutiveModel &model;
    unsigned int             dim;
    MaterialState            state;
    double                   lat = 1, ax = 1;

    /// Returns (axial Cauchy stress, lateral stretch) after the step.
    std::pair<double, double>
    step(double new_ax, double dt)
    {
      auto residual = [&](double new_lat, MaterialState &trial, StressResponse &r) {
        StrainIncrement inc;
        inc.dt = dt;
        inc.f  = unit_symmetric_tensor<3>();
        inc.f[0][0] = new_lat / lat;
        inc.f[1][1] = new_ax / ax;
        if (dim == 3)
          inc.f[2][2] = new_lat / lat;
        model.update(inc, state, trial, r);
        const double p = model.bulk_modulus() * std::log(trial.J);
        return p + r.tau_dev[0][0];
      };
      double         x = lat, h = 1e-7;
      MaterialState  trial;
      StressResponse r;
      for (unsigned int it = 0; it < 50; ++it)
        {
          const double g  = residual(x, trial, r);
          MaterialState  t2;
          StressResponse r2;
          const double dg = (residual(x * (1 + h), t2, r2) - residual(x * (1 - h), t2, r2)) / (2 * h * x);
          const double dx = -g / dg;
          x += dx;
          if (std::abs(dx) < 1e-15 * x)
            break;
        }
      residual(x, trial, r);
      state = trial;
      lat   = x;
      ax    = new_ax;
      const double p = model.bulk_modulus() * std::log(trial.J);
      return {(p + r.tau_dev[1][1]) / trial.J, lat};
    }
  };

  bool
  validate(const std::string &scene, unsigned int dim)
  {
    const std::string out = "homogeneous_" + std::to_string(dim) + "d";
    std::string       a1 = "--set", a2 = "Output/Output directory=" + out, a3 = "--set", a4 = "Output/Quiet=true";
    std::string       file = std::string(PFEM_CUT_SOURCE_DIR) + "/prm/validation/" + scene;
    std::vector<char *> argv = {const_cast<char *>("pfem_cut"), file.data(), a1.data(), a2.data(), a3.data(), a4.data()};
    if (main_program(argv.size(), argv.data()) != 0)
      {
        std::cout << "FAIL " << scene << ": the run failed" << std::endl;
        return false;
      }

    // The same parameters build the model for the one-point integration.
    ParameterHandler prm;
    declare_all_parameters(prm);
    prm.parse_input(file);
    const auto model = ConstitutiveModelFactory::create(prm);
    prm.enter_subsection("Time");
    const double dt = prm.get_double("Time step");
    prm.leave_subsection();
    prm.enter_subsection("Physics");
    const double thickness = prm.get_double("Thickness");
    prm.leave_subsection();

    std::vector<std::string> header;
    const auto               rows = read_csv(out + "/statistics.csv", header);
    auto column = [&](const std::string &name) {
      return std::find(header.begin(), header.end(), name) - header.begin();
    };
    const auto   c_time = column("time"), c_ry = column("reaction_3_y"), c_ux = column("validation_value");
    const double L = 1e-3, v = prm.get_integer("Dimension") == 2 ? -1.0 : 1.0;

    OnePoint     point{*model, dim, MaterialState()};
    double       worst_stress = 0, worst_stretch = 0, final_strain = 0, final_stress = 0;
    for (const auto &row : rows)
      {
        const double t      = row[c_time];
        const double ax     = 1 + v * t / L;
        const auto [sigma, lat] = point.step(ax, dt);
        const double lat_fe = 1 + row[c_ux] / L;
        // Reaction per unit thickness over the current face width(s).
        const double area     = dim == 2 ? thickness * L * lat_fe : L * L * lat_fe * lat_fe;
        const double sigma_fe = row[c_ry] / area;
        worst_stress  = std::max(worst_stress, std::abs(sigma_fe - sigma) / std::abs(sigma));
        worst_stretch = std::max(worst_stretch, std::abs(lat_fe - lat) / lat);
        final_strain  = std::log(ax);
        final_stress  = sigma;
      }
    const bool ok = worst_stress < 1e-8 && worst_stretch < 1e-8 && std::abs(final_strain) >= 1.0 - 1e-9 &&
                    rows.size() == 100;
    std::cout << (ok ? "PASS " : "FAIL ") << scene << ": " << rows.size() << " steps to ε = " << final_strain
              << ", final σ = " << final_stress << " Pa; max relative error: stress " << worst_stress
              << ", lateral stretch " << worst_stretch << " (tolerance 1e-8)" << std::endl;
    return ok;
  }
} // namespace

int
main(int argc, char **argv)
{
  dealii::Utilities::MPI::MPI_InitFinalize mpi(argc, argv, 1);
  bool ok = validate("uniaxial_2d.prm", 2);
  ok      = validate("uniaxial_3d.prm", 3) && ok;
  return ok ? 0 : 1;
}
